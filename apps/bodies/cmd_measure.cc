// bodies measure --model SPEC [--shape NAME=VALUE ...]
// bodies measure RESULT_DIR            the measurements of a fitted body (its result.json)
// bodies measure --mesh FILE.obj|.ply [--model SPEC] [--basis NAME]
//                                      a rest-pose mesh in the model's topology
//                                      (measure/mesh_measure.h)

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "apps/bodies/commands.h"
#include "core/error.h"
#include "core/json_file.h"
#include "io/ply.h"
#include "measure/measurements.h"
#include "measure/mesh_measure.h"
#include "model/model_spec.h"
#include "model/obj_reader.h"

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

// The vertices of FILE.obj|.ply (3V, file units). An OBJ with more vertices than the model whose
// group "body" holds exactly its first model.num_vertices() (a MakeHuman base.obj export with
// its helper geometry) gives those.
Eigen::VectorXd MeshVertices(const std::string& path, const BodyModel& model) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) ThrowInputError(path, "missing");
  if (extension == ".ply") {
    const PlyMesh mesh = ReadPly(path);
    Eigen::VectorXd out(3 * mesh.num_vertices());
    for (int i = 0; i < mesh.num_vertices(); ++i) out.segment<3>(3 * i) = mesh.points[i];
    return out;
  }
  if (extension != ".obj") {
    ThrowInputError(path, "unknown mesh format '" + extension + "' (expected .obj or .ply)");
  }
  const ObjMesh mesh = ReadObj(path);
  const int n = model.num_vertices();
  const int body = mesh.FindGroup("body");
  if (mesh.num_vertices() > n && body >= 0) {
    const std::vector<int> vertices = mesh.GroupVertices(body);
    if (static_cast<int>(vertices.size()) == n && vertices.back() == n - 1)
      return mesh.positions.head(3 * n);
  }
  return mesh.positions;
}

// The scale from the file's units to metres: the one of m, dm (MakeHuman), cm or mm that makes
// the mesh's vertical extent an adult's or a child's stature (0.5-2.6 m).
double MetresPerUnit(const std::string& path, const Eigen::VectorXd& vertices) {
  double low = INFINITY, high = -INFINITY;
  for (Eigen::Index i = 1; i < vertices.size(); i += 3) {
    low = std::min(low, vertices[i]);
    high = std::max(high, vertices[i]);
  }
  for (const double scale : {1.0, 0.1, 0.01, 0.001})
    if (scale * (high - low) >= 0.5 && scale * (high - low) <= 2.6) return scale;
  ThrowInputError(path, "its height (" + std::to_string(high - low) +
                            " file units, +Y up) is no body's stature in m, dm, cm or mm");
}

}  // namespace

void AddMeasureCommand(CLI::App& app) {
  auto options = std::make_shared<ModelOptions>();
  auto result = std::make_shared<std::string>();
  auto mesh = std::make_shared<std::string>();
  CLI::App* measure =
      app.add_subcommand("measure", "Body measurements (cm) of a shaped rest-pose body");
  measure->add_option("result", *result, "A fit's result folder (or its result.json)");
  measure->add_option("--mesh", *mesh,
                      "A rest-pose mesh in the model's topology (.obj or .ply; m, dm, cm or mm)");
  AddModelOptions(*measure, *options, /*with_shape=*/true);
  measure->callback([options, result, mesh, measure] {
    if (!mesh->empty()) {
      if (!result->empty() || !options->shape.empty())
        ThrowInputError("measure", "--mesh goes without RESULT_DIR and --shape");
      const BodyModel model = LoadModel(options->spec, options->basis);
      Eigen::VectorXd vertices = MeshVertices(*mesh, model);
      const BodyModel mesh_model = ModelWithRestMesh(model, vertices, *mesh);
      const double scale = MetresPerUnit(*mesh, mesh_model.vertex_mean);
      const BodyModel scaled = ModelWithRestMesh(model, scale * mesh_model.vertex_mean, *mesh);
      BodyMeasurer measurer(scaled);
      Measurements m;
      try {
        m = measurer.Measure(Eigen::VectorXd());
      } catch (const InputError& e) {
        ThrowInputError(*mesh, std::string("cannot be measured: ") + e.what());
      }
      const nlohmann::json out = {{"model", model.name},
                                  {"mesh", *mesh},
                                  {"metres_per_unit", scale},
                                  {"measurements_cm", MeasurementsToJson(m)},
                                  {"landmarks_cm", LandmarkHeightsToJson(m)},
                                  {"sides_cm", SideMeasurementsToJson(m)}};
      std::printf("%s\n", out.dump(2).c_str());
      return;
    }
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
