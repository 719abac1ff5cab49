// PLY meshes and point clouds (io/ply.h), ascii and binary_little_endian.

#include "fuzz/fuzz_files.h"
#include "io/ply.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = bodies::fuzz::WriteFile("mesh.ply", bodies::fuzz::AsText(data, size));
  bodies::fuzz::ExpectOnlyInputErrors([&] { (void)bodies::ReadPly(path); });
  return 0;
}
