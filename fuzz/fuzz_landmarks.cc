// landmarks.json (io/landmarks_file.h), read and looked up as the fit does.

#include "fuzz/fuzz_files.h"
#include "io/landmarks_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path =
      bodies::fuzz::WriteFile("landmarks.json", bodies::fuzz::AsText(data, size));
  bodies::fuzz::ExpectOnlyInputErrors([&] {
    const bodies::LandmarksFile landmarks = bodies::ReadLandmarksFile(path);
    (void)landmarks.FindJoint("head");
    (void)landmarks.FindFrame(0);
  });
  return 0;
}
