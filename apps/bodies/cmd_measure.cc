// bodies measure --model SPEC [--shape NAME=VALUE ...]

#include <cstdio>
#include <memory>

#include "apps/bodies/commands.h"
#include "measure/measurements.h"
#include "model/model_spec.h"

namespace bodies::app {

void AddMeasureCommand(CLI::App& app) {
  auto options = std::make_shared<ModelOptions>();
  CLI::App* measure =
      app.add_subcommand("measure", "Body measurements (cm) of a shaped rest-pose body");
  AddModelOptions(*measure, *options, /*with_shape=*/true);
  measure->callback([options] {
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
