// bodies model info | export

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/bodies/commands.h"
#include "core/error.h"
#include "core/json_file.h"
#include "model/gltf_export.h"
#include "model/mesh_export.h"
#include "model/model_spec.h"
#include "model/skinning.h"

namespace bodies::app {
namespace {

constexpr double kCentimetresPerMetre = 100.0;

// A pose file is JSON: either an array of numbers in the layout of model/skinning.h, or an object
// with such an array under "pose" (a frame of result.json or gt.json).
Eigen::VectorXd ReadPoseFile(const std::string& path, const BodyModel& model) {
  const nlohmann::json j = ReadJsonFile(path, "pose file");
  const nlohmann::json& values = j.is_object() && j.contains("pose") ? j["pose"] : j;
  if (!values.is_array())
    ThrowInputError(path, "expected an array of numbers or {\"pose\": [...]}");
  if (static_cast<int>(values.size()) != model.pose_size()) {
    ThrowInputError(path, "pose has " + std::to_string(values.size()) +
                              " values, the model needs " + std::to_string(model.pose_size()));
  }
  Eigen::VectorXd pose(model.pose_size());
  for (int i = 0; i < model.pose_size(); ++i) {
    if (!values[i].is_number() || !std::isfinite(values[i].get<double>())) {
      ThrowInputError(path, "pose value " + std::to_string(i) + " is not a finite number");
    }
    pose[i] = values[i].get<double>();
  }
  return pose;
}

void RunInfo(const ModelOptions& options) {
  const BodyModel model = LoadModel(options.spec, options.basis);
  nlohmann::json bones = nlohmann::json::array();
  for (const auto& name : model.skeleton.bone_names) bones.push_back(name);
  nlohmann::json tracked = nlohmann::json::array();
  for (const int b : model.tracked_bones) tracked.push_back(model.skeleton.bone_names[b]);
  nlohmann::json landmarks = nlohmann::json::array();
  for (const auto& l : model.landmarks) landmarks.push_back(l.name);
  const nlohmann::json out = {{"model", model.name},
                              {"basis", model.basis_name},
                              {"vertices", model.num_vertices()},
                              {"triangles", model.num_triangles()},
                              {"joints", model.num_bones()},
                              {"joint_names", bones},
                              {"tracked_joints", tracked},
                              {"tracker_joints", landmarks},
                              {"pose_size", model.pose_size()},
                              {"blendshapes", model.blendshape_names},
                              {"height_cm", kCentimetresPerMetre * model.Height(Eigen::VectorXd())},
                              {"has_uvs", !model.corner_uvs.empty()}};
  std::printf("%s\n", out.dump(2).c_str());
}

void RunExport(const ModelOptions& options, const std::string& pose_file, const std::string& out) {
  const BodyModel model = LoadModel(options.spec, options.basis);
  const Eigen::VectorXd shape = ShapeFromAssignments(model, options.shape);
  const auto dot = out.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : out.substr(dot);
  if (ext != ".obj" && ext != ".ply" && ext != ".glb") {
    ThrowInputError(out, "unknown output format (expected .obj, .ply or .glb)");
  }
  if (pose_file.empty()) {
    WriteMesh(out, model, shape);
    return;
  }
  const Eigen::VectorXd pose = ReadPoseFile(pose_file, model);
  if (ext == ".glb") {
    // The pose travels as a one-frame animation, so the file keeps its rest pose and skin.
    GltfOptions gltf;
    gltf.poses = {pose};
    WriteGlb(out, model, shape, gltf);
    return;
  }
  Skinner skinner(model);
  skinner.SetShape(shape);
  skinner.SetPose(pose);
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  if (ext == ".obj") {
    WriteObj(out, model, posed);
  } else {
    WritePly(out, model, posed);
  }
}

}  // namespace

void AddModelCommands(CLI::App& app) {
  CLI::App* model = app.add_subcommand("model", "Inspect or export a body model");
  model->require_subcommand(1);

  auto info_options = std::make_shared<ModelOptions>();
  CLI::App* info = model->add_subcommand("info", "Print the model's sizes and blendshapes as JSON");
  AddModelOptions(*info, *info_options, /*with_shape=*/false);
  info->callback([info_options] { RunInfo(*info_options); });

  auto export_options = std::make_shared<ModelOptions>();
  auto pose_file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  CLI::App* exp = model->add_subcommand(
      "export", "Write the (shaped, optionally posed) body as OBJ, PLY or glb");
  AddModelOptions(*exp, *export_options, /*with_shape=*/true);
  exp->add_option("--pose", *pose_file, "JSON pose vector (array, or object with \"pose\")");
  exp->add_option("--out", *out, "Output file: .obj, .ply or .glb")->required();
  exp->callback([=] { RunExport(*export_options, *pose_file, *out); });
}

}  // namespace bodies::app
