// PCD point clouds (io/pcd.h), every encoding; an organized cloud goes on to depth and intrinsics
// as the importer does.

#include "fuzz/fuzz_files.h"
#include "io/pcd.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = bodies::fuzz::WriteFile("cloud.pcd", bodies::fuzz::AsText(data, size));
  bodies::fuzz::ExpectOnlyInputErrors([&] {
    const bodies::PointCloud cloud = bodies::ReadPcd(path);
    if (!cloud.organized()) return;
    bodies::Image<std::uint16_t> depth;
    bodies::Image<bodies::Rgb8> rgb;
    bodies::CloudToDepth(cloud, 0.001, depth, &rgb);
    (void)bodies::EstimateIntrinsics(cloud, path);
  });
  return 0;
}
