// bodies eval RESULT SEQ [RESULT SEQ ...] [--json-only] [--out FILE]
//
// Accuracy of fitted results against the ground truth of simulated sequences. The report is JSON
// on stdout (format bodies-eval/1, for scripts); the same as readable tables on stderr, so that
// `bodies eval ... > eval.json` keeps the JSON clean (--json-only leaves the tables out).

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/bodies/commands.h"
#include "apps/bodies/progress_bar.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "pipeline/evaluation.h"

namespace bodies::app {

void AddEvalCommand(CLI::App& app) {
  struct Args {
    std::vector<std::string> paths;
    bool json_only = false;
    std::string out;
    std::string truth = "body";
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Accuracy of fitted results against ground truth (ISO 20685-1, paper Table 1)");
  cmd->add_option("pairs", args->paths,
                  "RESULT SEQ pairs: a fit's output folder (or its result.json) and the simulated "
                  "sequence it was fitted to (with gt/gt.json)")
      ->required();
  cmd->add_flag("--json-only", args->json_only, "Print the JSON only, without the tables");
  cmd->add_option("--out", args->out, "Also write the JSON report to this file");
  cmd->add_option("--truth", args->truth,
                  "The true measurements: body, or outer (a loose layer's outer surface: what a "
                  "tape or scanner measures over the clothes; simulate --clothing loose)")
      ->check(CLI::IsMember({"body", "outer"}))
      ->capture_default_str();
  cmd->callback([args] {
    if (args->paths.size() % 2 != 0) {
      ThrowInputError("eval", "expected RESULT SEQ pairs, got " +
                                  std::to_string(args->paths.size()) + " paths");
    }
    std::vector<SequenceEvaluation> sequences;
    for (std::size_t i = 0; i < args->paths.size(); i += 2) {
      sequences.push_back(EvaluateSequenceFolders(
          args->paths[i], args->paths[i + 1],
          args->truth == "outer" ? "measurements_outer_cm" : "measurements_cm"));
    }
    const Evaluation evaluation = Evaluate(std::move(sequences), EvaluationOptions{});
    const std::string json = EvaluationToJson(evaluation).dump(1) + "\n";
    if (!args->out.empty()) WriteFileAtomically(args->out, json);
    std::fputs(json.c_str(), stdout);
    if (!args->json_only && !Quiet()) std::fputs(EvaluationTable(evaluation).c_str(), stderr);
  });
}

}  // namespace bodies::app
