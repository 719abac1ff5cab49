// MakeHuman skinning weights (.mhw / MPFB2 JSON, model/makehuman.h): the input is
// rigs/weights.game_engine.json beside a valid skeleton (see fuzz_mhskel.cc).

#include "fuzz/fuzz_files.h"
#include "fuzz/mh_fixture.h"
#include "model/makehuman.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool skeleton_written =
      (bodies::fuzz::WriteFile("mh/rigs/game_engine.mhskel", bodies::fuzz::kMinimalSkeleton), true);
  (void)skeleton_written;
  bodies::fuzz::WriteFile("mh/rigs/weights.game_engine.json", bodies::fuzz::AsText(data, size));
  bodies::fuzz::ExpectOnlyInputErrors(
      [&] { bodies::LoadMakeHumanModel((bodies::fuzz::ScratchFolder() / "mh").string()); });
  return 0;
}
