// How close the blendshape basis can come to a simulated subject whose rest surface carries
// non-blendshape bumps (`bodies simulate --displacement N`): for each sequence, the weights that
// best fit the TRUE rest vertices (gt/body_rest.obj) in least squares, bounded to [0, 1], and
// the measurement errors (cm) of (a) the true blendshape weights without the bumps and (b) that
// best fit, both against gt's measurements (which include the bumps). No fit from depth data can
// be expected to beat (b) on average: it is the floor the basis sets.
//
// Usage: basis_floor --model SPEC [--basis NAME] SEQ [SEQ ...]
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "measure/measurements.h"
#include "model/model_spec.h"
#include "model/obj_reader.h"
#include "pipeline/session.h"
#include "solve/shape_solver.h"

int main(int argc, char** argv) {
  CLI::App app("Measurement error of the best in-basis fit to the true rest surface");
  std::string spec = "default", basis;
  std::vector<std::string> sequences;
  app.add_option("--model", spec);
  app.add_option("--basis", basis);
  app.add_option("sequences", sequences)->required();
  CLI11_PARSE(app, argc, argv);
  try {
    using namespace bodies;
    const BodyModel model = LoadModel(spec, basis);
    const char* keys[] = {"chest", "waist", "hips", "thigh", "upper_arm", "height"};
    std::printf("%-28s %-6s", "sequence", "shape");
    for (const char* k : keys) std::printf(" %9s", k);
    std::printf("\n");
    ShapeSolverOptions options;
    options.regularization = ShapeRegularization::kL2;
    ShapeSolver solver(options);
    double sum_abs[2][6] = {};
    for (const std::string& sequence : sequences) {
      std::ifstream gt_file(sequence + "/gt/gt.json");
      const nlohmann::json gt = nlohmann::json::parse(gt_file);
      const ObjMesh rest = ReadObj(sequence + "/gt/body_rest.obj");
      if (rest.positions.size() != model.vertex_mean.size())
        ThrowInputError(sequence + "/gt/body_rest.obj", "vertex count differs from the model's");
      const Eigen::VectorXd truth = ShapeFromGroundTruth(model, sequence);
      // min |B s - (v - mean)|^2 = s^T (B^T B) s - 2 s^T B^T (v - mean) + const.
      ShapeQuadratic energy;
      energy.A = model.vertex_basis.transpose() * model.vertex_basis;
      energy.r = model.vertex_basis.transpose() * (rest.positions - model.vertex_mean);
      energy.c = (rest.positions - model.vertex_mean).squaredNorm();
      Eigen::VectorXd best = truth;
      solver.Solve(energy, best);
      const Eigen::VectorXd* shapes[2] = {&truth, &best};
      const char* names[2] = {"truth", "best"};
      for (int i = 0; i < 2; ++i) {
        const nlohmann::json cm = MeasurementsToJson(MeasureBody(model, *shapes[i]));
        std::printf("%-28s %-6s",
                    sequence.substr(sequence.size() > 28 ? sequence.size() - 28 : 0).c_str(),
                    names[i]);
        for (int k = 0; k < 6; ++k) {
          const double error =
              cm[keys[k]].get<double>() - gt["measurements_cm"][keys[k]].get<double>();
          sum_abs[i][k] += std::abs(error);
          std::printf(" %+9.2f", error);
        }
        std::printf("\n");
      }
    }
    for (int i = 0; i < 2; ++i) {
      std::printf("%-28s %-6s", "mean |error|", i == 0 ? "truth" : "best");
      for (int k = 0; k < 6; ++k) std::printf(" %9.2f", sum_abs[i][k] / sequences.size());
      std::printf("\n");
    }
  } catch (const bodies::InputError& e) {
    std::fprintf(stderr, "basis_floor: %s\n", e.what());
    return 2;
  }
  return 0;
}
