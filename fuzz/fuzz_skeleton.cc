// Skeleton files of other trackers (io/skeleton_files.h, io/realdepth.h ReadMsrSkeleton): the
// first byte picks msr20, nite15 or kinect2, the rest is the file; an accepted file is turned
// into landmarks as the importer does.

#include "fuzz/fuzz_files.h"
#include "io/skeleton_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bodies::SkeletonFormat formats[] = {bodies::SkeletonFormat::kMsr20,
                                            bodies::SkeletonFormat::kNite15,
                                            bodies::SkeletonFormat::kKinect2};
  const bodies::SkeletonFormat format = formats[data[0] % 3];
  const std::string path =
      bodies::fuzz::WriteFile("skeleton.txt", bodies::fuzz::AsText(data + 1, size - 1));
  bodies::fuzz::ExpectOnlyInputErrors([&] {
    const bodies::TrackerSkeleton skeleton = bodies::ReadTrackerSkeleton(path, format);
    const int frames = static_cast<int>(skeleton.frames.size());
    (void)bodies::ToLandmarks(skeleton, frames, bodies::SkeletonConvention{});
  });
  return 0;
}
