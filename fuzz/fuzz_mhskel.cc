// MakeHuman skeletons (.mhskel, model/makehuman.h): the input is rigs/game_engine.mhskel beside
// a valid weights file. LoadMakeHumanModel reads the rig before the mesh, so an accepted rig ends
// in the InputError for the missing base.obj.

#include "fuzz/fuzz_files.h"
#include "fuzz/mh_fixture.h"
#include "model/makehuman.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool weights_written =
      (bodies::fuzz::WriteFile("mh/rigs/weights.game_engine.json", bodies::fuzz::kMinimalWeights),
       true);
  (void)weights_written;
  bodies::fuzz::WriteFile("mh/rigs/game_engine.mhskel", bodies::fuzz::AsText(data, size));
  bodies::fuzz::ExpectOnlyInputErrors(
      [&] { bodies::LoadMakeHumanModel((bodies::fuzz::ScratchFolder() / "mh").string()); });
  return 0;
}
