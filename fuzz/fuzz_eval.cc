// result.json as `bodies eval` reads it (pipeline/evaluation.h EvaluateSequenceFolders), against
// a valid two-frame gt/gt.json, then scored and reported as eval does.

#include <nlohmann/json.hpp>

#include "fuzz/fuzz_files.h"
#include "pipeline/evaluation.h"

namespace {

constexpr const char* kGroundTruth = R"({"format": "bodies-gt/1", "model": "default",
    "subject": {"kind": "random", "seed": 1},
    "measurements_cm": {"chest": 95, "waist": 80, "hips": 100, "thigh": 55, "upper_arm": 30,
                        "height": 175},
    "frames": [{"index": 0, "joints_camera": {"head": [0, 0, 2], "neck": [0, 0.2, 2]}},
               {"index": 1, "joints_camera": {"head": [0, 0, 2.1], "neck": [0, 0.2, 2.1]}}]})";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool gt_written = (bodies::fuzz::WriteFile("seq/gt/gt.json", kGroundTruth), true);
  (void)gt_written;
  const std::string result =
      bodies::fuzz::WriteFile("result.json", bodies::fuzz::AsText(data, size));
  bodies::fuzz::ExpectOnlyInputErrors([&] {
    std::vector<bodies::SequenceEvaluation> sequences;
    sequences.push_back(
        bodies::EvaluateSequenceFolders(result, (bodies::fuzz::ScratchFolder() / "seq").string()));
    sequences.push_back(sequences.front());  // two sequences: confidence intervals too
    const bodies::Evaluation evaluation = bodies::Evaluate(sequences, {});
    (void)bodies::EvaluationToJson(evaluation);
    (void)bodies::EvaluationTable(evaluation);
  });
  return 0;
}
