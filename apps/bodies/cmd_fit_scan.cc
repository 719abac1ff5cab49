// bodies fit-scan SCAN.ply|.obj|.pcd --out DIR [--up AXIS] [--model SPEC] [--basis NAME]
//
// Fits pose and shape to one full-body 3D scan (pipeline/scan_fit.h) and writes fit's outputs
// into DIR: result.json (bodies-result/1, one frame: the scan), body_rest.obj, body.glb (the
// fitted pose as a one-keyframe animation), tags.svg, report.html. Joints and pose are in the
// scan's own coordinates. When the scan's folder holds gt/gt.json (a simulated scan, `bodies
// simulate --scan`), the report compares with that truth, as `bodies eval DIR SCAN_FOLDER` does.
// Everything goes through a staging folder renamed to DIR at the end; a scan the model cannot
// explain (fewer than half its points near the fitted body) is an error, and nothing is written.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/bodies/commands.h"
#include "apps/bodies/progress_bar.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "io/tag_cloud.h"
#include "measure/measurements.h"
#include "model/gltf_export.h"
#include "model/mesh_export.h"
#include "model/model_spec.h"
#include "model/skinning.h"
#include "pipeline/scan_fit.h"
#include "report/report_page.h"
#include "sim/simulator.h"

namespace bodies::app {
namespace {

namespace fs = std::filesystem;

// A fit explaining fewer scan points than this is no body (a chair, a room); below `good` it is
// doubtful. Share of the sampled scan points with a fitted vertex within the final gate.
constexpr double kFailedExplained = 0.5;
constexpr double kGoodExplained = 0.9;

nlohmann::json Vec3Json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

struct FitScanArgs {
  std::string scan;
  std::string out;
  std::string up = "y";
  ModelOptions model;
};

void RunFitScan(const FitScanArgs& args) {
  if (args.out.empty()) ThrowInputError("fit-scan", "--out DIR is required");
  const Eigen::Matrix3d up_from_scan = UpFromAxis(args.up);
  StagedFolder output(args.out, "result.json");
  const fs::path& staging = output.path();
  Scan scan = ReadScan(args.scan);
  for (Eigen::Vector3d& p : scan.points) p = up_from_scan * p;
  for (Eigen::Vector3d& n : scan.normals) n = up_from_scan * n;
  const BodyModel model = LoadModel(args.model.spec, args.model.basis);

  ScanFitOptions options;
  ProgressBar bar("fit-scan", options.headings * options.heading_rounds + options.rounds, "rounds");
  const ScanFitResult fit =
      FitScan(model, scan, options, args.scan, [&](int done, int) { bar.Update(done); });
  bar.Finish();
  if (fit.explained < kFailedExplained) {
    ThrowInputError(args.scan, "the fit failed: the fitted body explains " +
                                   std::to_string(static_cast<int>(100 * fit.explained)) +
                                   " % of the scan's points (not a full body?)");
  }
  std::vector<std::string> reasons;
  if (fit.explained < kGoodExplained) {
    reasons.push_back("the fitted body explains " +
                      std::to_string(static_cast<int>(100 * fit.explained)) +
                      " % of the scan's points (below 90 %)");
  }

  // Back to the scan's own coordinates: joints and pose as the scan has them.
  Eigen::Isometry3d scan_from_up = Eigen::Isometry3d::Identity();
  scan_from_up.linear() = up_from_scan.transpose();
  Skinner skinner(model);
  skinner.SetShape(fit.shape);
  const Eigen::Vector3d root_head = skinner.rest_joints().head<3>();
  const Eigen::VectorXd pose_in_scan = PoseInCamera(fit.pose, scan_from_up, root_head);
  skinner.SetPose(pose_in_scan);
  Eigen::VectorXd joints;
  skinner.LandmarkJacobians(joints, nullptr, nullptr);
  nlohmann::json joints_json = nlohmann::json::object();
  for (std::size_t j = 0; j < model.landmarks.size(); ++j)
    joints_json[model.landmarks[j].name] =
        Vec3Json(joints.segment<3>(3 * static_cast<Eigen::Index>(j)));

  BodyMeasurer measurer(model);
  const Measurements m = measurer.Measure(fit.shape);
  nlohmann::json shape_json = nlohmann::json::object();
  for (int k = 0; k < model.num_shapes(); ++k) shape_json[model.blendshape_names[k]] = fit.shape[k];
  nlohmann::json frame = {
      {"index", 0},
      {"joints_camera", joints_json},
      {"pose", std::vector<double>(pose_in_scan.data(), pose_in_scan.data() + pose_in_scan.size())},
      {"energy", fit.score_m2},
      {"discrepancy_m", fit.rms_m},
      {"explained", fit.explained},
      {"used_for_shape", true},
      {"reason", nullptr}};
  const std::string verdict = reasons.empty() ? "good" : "doubtful";
  nlohmann::json result = {{"format", "bodies-result/1"},
                           {"model", args.model.spec},
                           {"basis", model.basis_name},
                           {"reg", "l1"},
                           {"mode", "scan"},
                           {"scan",
                            {{"file", args.scan},
                             {"up", args.up},
                             {"points_read", fit.points_read},
                             {"points_used", fit.points_used},
                             {"heading_rad", fit.heading_rad},
                             {"heading_scores_m2", fit.heading_scores_m2},
                             {"score_m2", fit.score_m2},
                             {"rms_m", fit.rms_m},
                             {"correspondences", fit.correspondences},
                             {"explained", fit.explained}}},
                           {"shape", shape_json},
                           {"measurements_cm", MeasurementsToJson(m)},
                           {"landmarks_cm", LandmarkHeightsToJson(m)},
                           {"measurements_unavailable", nlohmann::json::object()},
                           {"frames", nlohmann::json::array({frame})},
                           {"frames_used_for_shape", 1},
                           {"warnings", reasons},
                           {"quality",
                            {{"verdict", verdict},
                             {"reasons", reasons},
                             {"explained", fit.explained},
                             {"discrepancy_m", fit.rms_m}}},
                           {"timings_ms",
                            {{"prepare", fit.prepare_ms},
                             {"headings", fit.headings_ms},
                             {"refine", fit.refine_ms},
                             {"total", fit.total_ms}}},
                           {"options",
                            {{"voxel_m", options.voxel_m},
                             {"headings", options.headings},
                             {"heading_rounds", options.heading_rounds},
                             {"rounds", options.rounds},
                             {"gate_m", {options.gate_start_m, options.gate_end_m}},
                             {"max_correspondences", options.max_correspondences}}}};

  skinner.SetPose(Eigen::VectorXd::Zero(model.pose_size()));
  WriteObj((staging / "body_rest.obj").string(), model, skinner.rest_vertices());
  std::vector<std::pair<std::string, double>> tags;
  for (int k = 0; k < model.num_shapes(); ++k)
    tags.emplace_back(model.blendshape_names[k], fit.shape[k]);
  WriteTagCloudSvg((staging / "tags.svg").string(), tags);
  WriteFileAtomically((staging / "result.json").string(), result.dump(1) + "\n");
  // The glb shows the fitted pose in the up-oriented frame (glTF is y-up).
  GltfOptions gltf;
  gltf.poses.push_back(fit.pose);
  WriteGlb((staging / "body.glb").string(), model, fit.shape, gltf);
  ReportOptions report;
  const fs::path scan_folder = fs::path(args.scan).parent_path();
  std::error_code ec;
  if (fs::exists(scan_folder / "gt" / "gt.json", ec))
    report.sequence = scan_folder.empty() ? "." : scan_folder.string();
  report.name = args.out;
  WriteReportPage(staging.string(), (staging / "report.html").string(), report);
  output.Publish();

  for (const std::string& reason : reasons)
    std::fprintf(stderr, "bodies: warning: %s: %s\n", args.scan.c_str(), reason.c_str());
  std::printf(
      "wrote %s: %d of %d points used, heading %.0f deg, rms %.1f mm, %.0f %% explained, "
      "%.1f s; quality %s\n",
      args.out.c_str(), fit.points_used, fit.points_read, fit.heading_rad * 180 / 3.14159265,
      1000 * fit.rms_m, 100 * fit.explained, fit.total_ms / 1000, verdict.c_str());
  std::printf("  height %.1f  chest %.1f  waist %.1f  hips %.1f  thigh %.1f  upper arm %.1f cm\n",
              m.height_cm, m.chest_cm, m.waist_cm, m.hips_cm, m.thigh_cm, m.upper_arm_cm);
}

}  // namespace

void AddFitScanCommand(CLI::App& app) {
  auto args = std::make_shared<FitScanArgs>();
  CLI::App* cmd = app.add_subcommand(
      "fit-scan", "Fit pose and shape to one full-body 3D scan (point cloud or mesh, metres)");
  cmd->add_option("scan", args->scan, "The scan: .ply, .obj or .pcd, in metres")->required();
  cmd->add_option("--out", args->out, "Output folder (result.json, body.glb, report.html, ...)")
      ->required();
  cmd->add_option("--up", args->up, "The scan's up axis: x, y, z, -x, -y or -z")
      ->capture_default_str();
  AddModelOptions(*cmd, args->model, /*with_shape=*/false);
  cmd->callback([args] { RunFitScan(*args); });
}

}  // namespace bodies::app
