// BVH motion capture (io/bvh_reader.h): read, then the first frames posed as the retargeting
// does.

#include "fuzz/fuzz_files.h"
#include "io/bvh_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = bodies::fuzz::WriteFile("clip.bvh", bodies::fuzz::AsText(data, size));
  bodies::fuzz::ExpectOnlyInputErrors([&] {
    const bodies::BvhClip clip = bodies::ReadBvh(path);
    std::vector<Eigen::Matrix3d> rotations;
    std::vector<Eigen::Vector3d> positions;
    for (int frame = -1; frame < std::min(clip.num_frames(), 2); ++frame)
      clip.WorldPose(frame, rotations, positions);
  });
  return 0;
}
