#include "sim/fused_scan.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/ply.h"
#include "measure/measurements.h"
#include "model/mesh_export.h"
#include "model/skinning.h"
#include "sim/kinect_noise.h"
#include "sim/motion.h"
#include "sim/rasterizer.h"
#include "sim/scene.h"
#include "sim/subject.h"

namespace bodies {
namespace {

// Streams of SimulatorSubSeed, 8 mod 16 so that they never meet the simulator's per-frame noise
// streams (5 mod 16) or its others (below 16).
constexpr std::uint64_t kHeadingStream = 24;
constexpr std::uint64_t kViewNoiseStream = 40;  // view k: + 16 k

nlohmann::json Vec3Json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

void FusedScanOptions::Check() const {
  if (views < 1 || views > 360) ThrowInputError("--views", "must be in [1, 360]");
  if (!(max_incidence_rad > 0 && max_incidence_rad <= std::numbers::pi / 2))
    ThrowInputError("--max-incidence", "must be in (0, 90] degrees");
}

FusedScan MakeFusedScan(const BodyModel& base_model, const std::string& model_spec,
                        const SimulatorOptions& options, const FusedScanOptions& scan) {
  options.Check();
  scan.Check();
  FusedScan out;
  const Subject subject = MakeSubject(base_model, options.subject, SimulatedSubjectSeed(options));
  out.subject_model = ModelOfSubject(base_model, subject);
  out.shape = subject.shape;
  const BodyModel& model = out.subject_model;
  const Motion motion =
      MotionFromSpec(options.motion, model, 1, options.fps, options.motion_options);

  Skinner skinner(model);
  skinner.SetShape(subject.shape);
  out.rest_vertices = skinner.rest_vertices();
  skinner.SetPose(motion.poses[0]);
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  double sole_y = INFINITY, top_y = -INFINITY;
  for (int i = 0; i < model.num_vertices(); ++i) {
    sole_y = std::min(sole_y, posed[3 * i + 1]);
    top_y = std::max(top_y, posed[3 * i + 1]);
  }
  std::mt19937_64 heading_rng(SimulatorSubSeed(options.seed, kHeadingStream));
  const double heading = scan.random_heading ? std::uniform_real_distribution<double>(
                                                   0, 2 * std::numbers::pi)(heading_rng)
                                             : 0.0;
  const Eigen::Isometry3d world_from_model =
      Eigen::Translation3d(0, -sole_y, 0) * Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY());

  // Camera distance and height as the simulator draws them; a tall subject steps back until the
  // whole body is in view with min_edge_margin_px to spare.
  std::mt19937_64 camera_rng(SimulatorSubSeed(options.seed, 2));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double distance =
      options.camera_distance_min_m +
      unit(camera_rng) * (options.camera_distance_max_m - options.camera_distance_min_m);
  const double height =
      options.camera_height_min_m +
      unit(camera_rng) * (options.camera_height_max_m - options.camera_height_min_m);
  const double stature = top_y - sole_y;
  const auto camera_at = [&](double d, double angle) {
    return CameraFromWorldLookingAt(
        Eigen::Vector3d(d * std::sin(angle), height, d * std::cos(angle)),
        Eigen::Vector3d(0, options.look_at_height_m, 0));
  };
  const auto fits = [&](double d) {
    const Eigen::Isometry3d c = camera_at(d, 0);
    const double margin = options.min_edge_margin_px;
    const Eigen::Vector3d top = c * Eigen::Vector3d(0, stature, 0);
    const Eigen::Vector3d sole = c * Eigen::Vector3d(0, 0, 0);
    return top.z() > 0 && sole.z() > 0 && options.camera.Project(top).y() >= margin &&
           options.camera.Project(sole).y() <= options.camera.height - 1 - margin;
  };
  if (options.min_edge_margin_px > 0)
    for (int step = 0; step < 500 && !fits(distance); ++step) distance += 0.01;

  const KinectNoiseOptions kinect_options = SensorNoiseOptions(options);
  KinectNoise kinect(kinect_options);
  RasterizerOptions raster_options;
  raster_options.render_normals = true;
  Rasterizer rasterizer(raster_options);
  RenderBuffers buffers;
  Image<std::uint16_t> depth_mm;
  MeshView view;
  view.vertices = std::span<const double>(posed.data(), static_cast<std::size_t>(posed.size()));
  view.triangles = model.triangles;
  view.world_from_mesh = world_from_model;
  const PinholeCamera& camera = options.camera;
  const double max_incidence = scan.max_incidence_rad;
  const int margin = scan.edge_margin_px < 0 ? kinect_options.max_bleed_px : scan.edge_margin_px;
  const double min_cos = std::cos(std::min(max_incidence, std::numbers::pi / 2));
  // A depth edge: a neighbour missing or this much farther or nearer (the sensor model's jump).
  const double edge_jump_mm = 1000 * kinect_options.bleed_min_jump_m;
  const auto near_edge = [&](int u, int v) {
    const double z = depth_mm(u, v);
    for (int dv = -margin; dv <= margin; ++dv)
      for (int du = -margin; du <= margin; ++du) {
        const int x = u + du, y = v + dv;
        if (x < 0 || y < 0 || x >= camera.width || y >= camera.height) return true;
        const double zn = depth_mm(x, y);
        if (zn == 0 || std::abs(zn - z) > edge_jump_mm) return true;
      }
    return false;
  };
  for (int k = 0; k < scan.views; ++k) {
    const double angle = 2 * std::numbers::pi * k / scan.views;
    const Eigen::Isometry3d camera_from_world = camera_at(distance, angle);
    const Eigen::Isometry3d world_from_camera = camera_from_world.inverse();
    rasterizer.Render(camera, camera_from_world, std::span<const MeshView>(&view, 1), buffers);
    kinect.Apply(
        buffers, camera,
        SimulatorSubSeed(options.seed, kViewNoiseStream + 16 * static_cast<std::uint64_t>(k)),
        depth_mm);
    for (int v = 0; v < camera.height; ++v) {
      for (int u = 0; u < camera.width; ++u) {
        const std::uint16_t mm = depth_mm(u, v);
        if (mm == 0) continue;
        const double z = 0.001 * mm;
        const Eigen::Vector3d point_in_camera((u - camera.cx) * z / camera.fx,
                                              (v - camera.cy) * z / camera.fy, z);
        const Eigen::Vector3f& normal = buffers.normal(u, v);
        if (normal.squaredNorm() > 0 &&
            std::abs(normal.cast<double>().dot(point_in_camera.normalized())) < min_cos)
          continue;
        if (margin > 0 && near_edge(u, v)) continue;
        out.points.push_back(world_from_camera * point_in_camera);
      }
    }
  }

  // --- truth ---
  BodyMeasurer measurer(model);
  const Measurements truth = measurer.Measure(subject.shape);
  Eigen::VectorXd joints;
  skinner.LandmarkJacobians(joints, nullptr, nullptr);
  nlohmann::json joints_json = nlohmann::json::object();
  for (std::size_t j = 0; j < model.landmarks.size(); ++j)
    joints_json[model.landmarks[j].name] =
        Vec3Json(world_from_model * Eigen::Vector3d(joints.segment<3>(3 * static_cast<long>(j))));
  const Eigen::VectorXd pose_in_world =
      PoseInCamera(motion.poses[0], world_from_model, skinner.rest_joints().head<3>());
  nlohmann::json shape_json = nlohmann::json::object();
  for (int k = 0; k < model.num_shapes(); ++k)
    shape_json[model.blendshape_names[k]] = subject.shape[k];
  out.truth = {
      {"format", "bodies-gt/1"},
      {"model", model_spec},
      {"basis", model.basis_name},
      {"subject",
       {{"kind", options.subject.kind},
        {"seed", options.subject_seed != 0 ? options.subject_seed : options.seed},
        {"displacement_bumps", options.subject.bumps}}},
      {"shape", shape_json},
      {"measurements_cm", MeasurementsToJson(truth)},
      {"landmarks_cm", LandmarkHeightsToJson(truth)},
      {"motion", options.motion},
      {"scan",
       {{"views", scan.views},
        {"points", out.points.size()},
        {"heading_rad", heading},
        {"camera_distance_m", distance},
        {"camera_height_m", height},
        {"max_incidence_rad", max_incidence},
        {"edge_margin_px", margin},
        {"frame", "world: Y up, floor y = 0, turntable axis x = z = 0"}}},
      {"noise", {{"model", options.noise ? "kinect1" : "none"}}},
      // One frame: joints and pose in the scan's (world) frame, as fit-scan reports them.
      {"frames",
       nlohmann::json::array(
           {{{"index", 0},
             {"joints_camera", joints_json},
             {"pose", std::vector<double>(pose_in_world.data(),
                                          pose_in_world.data() + pose_in_world.size())}}})}};
  return out;
}

void WriteFusedScan(const FusedScan& scan, const std::string& folder) {
  StagedFolder output(folder, "scan.ply");
  const std::filesystem::path& staging = output.path();
  WritePlyPoints((staging / "scan.ply").string(), scan.points, {},
                 "bodies simulated fused scan, metres, Y up");
  std::filesystem::create_directories(staging / "gt");
  WriteFileAtomically((staging / "gt" / "gt.json").string(), scan.truth.dump(1));
  WriteObj((staging / "gt" / "body_rest.obj").string(), scan.subject_model, scan.rest_vertices);
  output.Publish();
}

}  // namespace bodies
