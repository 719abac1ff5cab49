// MakeHuman .target files (model/target_file.h) for a 100-vertex mesh, applied as the model does.

#include "fuzz/fuzz_files.h"
#include "model/target_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr int kVertices = 100;
  const std::string path = bodies::fuzz::WriteFile("t.target", bodies::fuzz::AsText(data, size));
  bodies::fuzz::ExpectOnlyInputErrors([&] {
    const bodies::Target target = bodies::ReadTargetFile(path, kVertices);
    Eigen::VectorXd positions = Eigen::VectorXd::Zero(3 * kVertices);
    target.AddTo(0.5, 0.1, positions);
  });
  return 0;
}
