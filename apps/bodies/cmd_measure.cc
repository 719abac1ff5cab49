// bodies measure --model SPEC [--shape NAME=VALUE ...]
// bodies measure RESULT_DIR            the measurements of a fitted body (its result.json)

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "apps/bodies/commands.h"
#include "core/error.h"
#include "core/json_file.h"
#include "measure/measurements.h"
#include "model/model_spec.h"

namespace bodies::app {
namespace {

// RESULT_DIR/result.json (or that file): its model, measurements and the unavailable ones.
nlohmann::json MeasurementsOfResult(const std::string& result) {
  std::error_code ec;
  const std::string path = std::filesystem::is_directory(result, ec)
                               ? (std::filesystem::path(result) / "result.json").string()
                               : result;
  if (!std::filesystem::exists(path, ec)) ThrowInputError(path, "missing (not a fit result?)");
  const nlohmann::json json = ReadJsonFile(path, "result file");
  if (!json.is_object() || json.value("format", "") != "bodies-result/1")
    ThrowInputError(path, "not a bodies-result/1 file");
  if (!json.contains("measurements_cm") || !json["measurements_cm"].is_object())
    ThrowInputError(path, "missing object \"measurements_cm\"");
  return {{"model", json.value("model", "")},
          {"measurements_cm", json["measurements_cm"]},
          {"measurements_unavailable", json.value("measurements_unavailable", nlohmann::json())}};
}

}  // namespace

void AddMeasureCommand(CLI::App& app) {
  auto options = std::make_shared<ModelOptions>();
  auto result = std::make_shared<std::string>();
  CLI::App* measure =
      app.add_subcommand("measure", "Body measurements (cm) of a shaped rest-pose body");
  measure->add_option("result", *result, "A fit's result folder (or its result.json)");
  AddModelOptions(*measure, *options, /*with_shape=*/true);
  measure->callback([options, result, measure] {
    if (!result->empty()) {
      if (measure->count("--model") > 0 || !options->shape.empty())
        ThrowInputError("measure", "RESULT_DIR goes without --model and --shape");
      std::printf("%s\n", MeasurementsOfResult(*result).dump(2).c_str());
      return;
    }
    const BodyModel model = LoadModel(options->spec, options->basis);
    const Eigen::VectorXd shape = ShapeFromAssignments(model, options->shape);
    BodyMeasurer measurer(model);
    const Measurements m = measurer.Measure(shape);
    const nlohmann::json out = {{"model", model.name},
                                {"measurements_cm", MeasurementsToJson(m)},
                                {"landmarks_cm", LandmarkHeightsToJson(m)},
                                {"sides_cm", SideMeasurementsToJson(m)}};
    std::printf("%s\n", out.dump(2).c_str());
  });
}

}  // namespace bodies::app
