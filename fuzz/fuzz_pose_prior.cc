// Pose prior files (energy/pose_prior.h PosePrior::Load).

#include "energy/pose_prior.h"
#include "fuzz/fuzz_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = bodies::fuzz::WriteFile("prior.json", bodies::fuzz::AsText(data, size));
  bodies::fuzz::ExpectOnlyInputErrors([&] { (void)bodies::PosePrior::Load(path); });
  return 0;
}
