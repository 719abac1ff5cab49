#include "sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/rotation.h"
#include "io/landmarks_file.h"
#include "io/sequence.h"
#include "measure/measurements.h"
#include "model/mesh_export.h"
#include "model/skinning.h"
#include "sim/clothing.h"
#include "sim/motion.h"
#include "sim/rasterizer.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

// Independent seeds for the independent random processes of one sequence, so that switching
// one off (e.g. --no-landmarks) does not change the others.
std::uint64_t SubSeed(std::uint64_t seed, std::uint64_t stream) {
  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                         static_cast<std::uint32_t>(stream)};
  std::array<std::uint32_t, 2> out{};
  sequence.generate(out.begin(), out.end());
  return (static_cast<std::uint64_t>(out[0]) << 32) | out[1];
}
enum Stream : std::uint64_t {
  kSubjectStream = 1,
  kCameraStream,
  kSceneStream,
  kTrackerStream,
  kNoiseStream,  // per frame f: kNoiseStream + 16 f
  // Later streams stay off kNoiseStream + 16 f (5 mod 16).
  kSecondPersonStream,
  kClothingStream,
  kLeaveStream,
  kCrossingStream
};

std::uint64_t SubjectSeed(const SimulatorOptions& options) {
  return SubSeed(options.subject_seed != 0 ? options.subject_seed : options.seed, kSubjectStream);
}

nlohmann::json Vec3Json(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

nlohmann::json MatrixJson(const Eigen::Matrix4d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

nlohmann::json NoiseJson(const SimulatorOptions& o) {
  const KinectNoiseOptions& k = o.kinect;
  return {{"model", o.noise ? "kinect1" : "none"},
          {"quantization", o.noise && k.quantization},
          {"axial_noise", o.noise && k.axial_noise},
          {"lateral_noise", o.noise && k.lateral_noise},
          {"grazing_dropout", o.noise && k.grazing_dropout},
          {"projector_shadows", o.noise && k.projector_shadows},
          {"range_limits", o.noise && k.range_limits},
          {"random_holes", o.noise && k.random_holes},
          {"edge_bleeding", o.noise && k.edge_bleeding},
          {"baseline_m", k.baseline_m},
          {"disparity_step_px", k.disparity_step_px}};
}

// "0.15 m": a length for a message (std::to_string prints six decimals).
std::string Metres(double m) {
  std::ostringstream out;
  out << m << " m";
  return out.str();
}

// Uniform in [lo, hi] from `rng` (the simulator's own draws, as for the camera).
double Draw(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  return lo + unit(rng) * (hi - lo);
}

// The second person of SimulatorOptions: who, where, and their walk in place.
struct SecondPerson {
  Subject subject;
  Motion motion;
  Eigen::Isometry3d world_from_model = Eigen::Isometry3d::Identity();
  double behind_m = 0, side_m = 0, yaw_rad = 0, height_m = 0;
};

SecondPerson MakeSecondPerson(const BodyModel& model, const SimulatorOptions& options, int frames) {
  SecondPerson person;
  const std::uint64_t seed = SubSeed(options.seed, kSecondPersonStream);
  SubjectOptions subject_options = options.subject;
  subject_options.kind = "random";  // someone other than a mean subject
  subject_options.bumps = 0;
  person.subject = MakeSubject(model, subject_options, seed);
  person.motion = MakeWalkMotion(model, frames, options.fps, options.motion_options);
  std::mt19937_64 rng(seed);
  person.behind_m =
      Draw(rng, options.second_person_min_behind_m, options.second_person_max_behind_m);
  person.side_m = Draw(rng, options.second_person_min_side_m, options.second_person_max_side_m) *
                  (Draw(rng, 0, 1) < 0.5 ? -1.0 : 1.0);
  person.yaw_rad = Draw(rng, 0, 2 * std::numbers::pi);
  const Eigen::VectorXd rest = model.RestVertices(person.subject.shape);
  double sole_y = INFINITY, top_y = -INFINITY;
  for (int i = 0; i < model.num_vertices(); ++i) {
    sole_y = std::min(sole_y, rest[3 * i + 1]);
    top_y = std::max(top_y, rest[3 * i + 1]);
  }
  person.height_m = top_y - sole_y;
  person.world_from_model = Eigen::Translation3d(person.side_m, -sole_y, -person.behind_m) *
                            Eigen::AngleAxisd(person.yaw_rad, Eigen::Vector3d::UnitY());
  return person;
}

// Half the image's width at `depth_m` from the camera (its wider side of the principal point).
double HalfViewWidth(const PinholeCamera& camera, double depth_m) {
  return std::max(camera.cx, camera.width - 1 - camera.cx) / camera.fx * depth_m;
}

// The subject's sideways offset (world X) at each frame of SimulatorOptions' leaving: out to
// `side` * out_m at walk_speed_mps, away_s there, and back.
std::vector<double> LeaveOffsets(const SimulatorOptions& o, int frames, double out_m, double side) {
  std::vector<double> x(static_cast<std::size_t>(frames), 0.0);
  if (o.leave_at_frame < 0) return x;
  const double step = o.walk_speed_mps / o.fps;
  const int walk = static_cast<int>(std::ceil(out_m / step));
  const int away = static_cast<int>(std::lround(o.away_s * o.fps));
  for (int f = o.leave_at_frame; f < frames; ++f) {
    const int t = f - o.leave_at_frame;
    const double d = t <= walk          ? std::min(out_m, t * step)
                     : t <= walk + away ? out_m
                                        : std::max(0.0, out_m - (t - walk - away) * step);
    x[static_cast<std::size_t>(f)] = side * d;
  }
  return x;
}

// SimulatorOptions' crossing person: who, and their walk across the view.
struct Crosser {
  Subject subject;
  Motion motion;
  double sole_y = 0, height_m = 0;
  double far_x_m = 0;    // they start at -direction * far_x_m and end at +direction * far_x_m
  double direction = 1;  // +1: walking towards +X
  double step_m = 0;     // per frame
  int start_frame = 0;

  Eigen::Isometry3d WorldFromModel(int f, double front_m) const {
    const double walked = std::clamp((f - start_frame) * step_m, 0.0, 2 * far_x_m);
    const double x = direction * (walked - far_x_m);
    // The model faces +Z; a quarter turn about +Y faces +X.
    return Eigen::Translation3d(x, -sole_y, front_m) *
           Eigen::AngleAxisd(direction * std::numbers::pi / 2, Eigen::Vector3d::UnitY());
  }
};

Crosser MakeCrosser(const BodyModel& model, const SimulatorOptions& options, int frames,
                    double far_x_m) {
  Crosser person;
  const std::uint64_t seed = SubSeed(options.seed, kCrossingStream);
  SubjectOptions subject_options = options.subject;
  subject_options.kind = "random";
  subject_options.bumps = 0;
  person.subject = MakeSubject(model, subject_options, seed);
  person.motion = MakeWalkMotion(model, frames, options.fps, options.motion_options);
  std::mt19937_64 rng(seed);
  person.direction = Draw(rng, 0, 1) < 0.5 ? -1.0 : 1.0;
  person.far_x_m = far_x_m;
  person.step_m = options.walk_speed_mps / options.fps;
  person.start_frame = options.cross_at_frame;
  const Eigen::VectorXd rest = model.RestVertices(person.subject.shape);
  double top_y = -INFINITY;
  person.sole_y = INFINITY;
  for (int i = 0; i < model.num_vertices(); ++i) {
    person.sole_y = std::min(person.sole_y, rest[3 * i + 1]);
    top_y = std::max(top_y, rest[3 * i + 1]);
  }
  person.height_m = top_y - person.sole_y;
  return person;
}

// What a skeleton tracker reports of the subject (SimulatorOptions::landmark_occlusion_m): a
// joint outside the image or hidden behind another object is missing; too few left, none.
void DropUnseenLandmarks(const SimulatorOptions& options, const RenderBuffers& ideal,
                         std::span<const Eigen::Vector3d> joints_in_camera, LandmarksFrame& frame) {
  std::size_t seen = 0;
  for (std::size_t j = 0; j < joints_in_camera.size(); ++j) {
    const Eigen::Vector3d& p = joints_in_camera[j];
    bool visible = p.z() > 0;
    if (visible) {
      const Eigen::Vector2d pixel = options.camera.Project(p);
      const int x = static_cast<int>(std::lround(pixel.x()));
      const int y = static_cast<int>(std::lround(pixel.y()));
      visible = x >= 0 && y >= 0 && x < options.camera.width && y < options.camera.height;
      if (visible && ideal.object_id(x, y) > 0 && ideal.depth_m(x, y) > 0)
        visible = ideal.depth_m(x, y) > p.z() - options.landmark_occlusion_m;
    }
    if (!visible) {
      frame.positions[j].reset();
      frame.confidence[j] = 0;
    }
    seen += frame.positions[j].has_value();
  }
  if (static_cast<double>(seen) < options.min_landmarks_seen_fraction * joints_in_camera.size()) {
    for (std::size_t j = 0; j < frame.positions.size(); ++j) {
      frame.positions[j].reset();
      frame.confidence[j] = 0;
    }
  }
}

// The share of the subject's vertices that project into the image and are not behind another
// object (landmark_occlusion_m): how much of them is in view, whichever way they face.
double VisibleShare(const SimulatorOptions& options, const RenderBuffers& ideal,
                    const Eigen::Isometry3d& camera_from_model, const Eigen::VectorXd& vertices) {
  const Eigen::Index count = vertices.size() / 3;
  Eigen::Index visible = 0;
  for (Eigen::Index i = 0; i < count; ++i) {
    const Eigen::Vector3d p = camera_from_model * Eigen::Vector3d(vertices.segment<3>(3 * i));
    if (!(p.z() > 0)) continue;
    const Eigen::Vector2d pixel = options.camera.Project(p);
    const int x = static_cast<int>(std::lround(pixel.x()));
    const int y = static_cast<int>(std::lround(pixel.y()));
    if (x < 0 || y < 0 || x >= options.camera.width || y >= options.camera.height) continue;
    const bool hidden = ideal.object_id(x, y) > 0 && ideal.depth_m(x, y) > 0 &&
                        ideal.depth_m(x, y) < p.z() - options.landmark_occlusion_m;
    visible += !hidden;
  }
  return count > 0 ? static_cast<double>(visible) / static_cast<double>(count) : 0.0;
}

// The sensor SDK's background removal (SimulatorOptions::remove_background).
void RemoveBackground(const RenderBuffers& ideal, double depth_scale, double tolerance_m,
                      Image<std::uint16_t>& depth) {
  for (int y = 0; y < depth.height(); ++y) {
    for (int x = 0; x < depth.width(); ++x) {
      const bool subject = ideal.object_id(x, y) == 0 &&
                           std::abs(depth(x, y) * depth_scale - ideal.depth_m(x, y)) <= tolerance_m;
      if (!subject) depth(x, y) = 0;
    }
  }
}

// Whether each measurement site of the rest body (heights above the soles; the upper arm at the
// shoulder-elbow midpoint), on the person's vertical axis, projects inside the image's rows.
nlohmann::json SitesInView(const Measurements& m, double upper_arm_height_m, double stature_m,
                           const PinholeCamera& camera, const Eigen::Isometry3d& camera_from_world,
                           double thigh_below_crotch_m) {
  const auto in_view = [&](double height_m) {
    const Eigen::Vector3d p = camera_from_world * Eigen::Vector3d(0, height_m, 0);
    if (p.z() <= 0) return false;
    const double row = camera.Project(p).y();
    return row >= 0 && row <= camera.height - 1;
  };
  return {{"chest", in_view(0.01 * m.chest_height_cm)},
          {"waist", in_view(0.01 * m.waist_height_cm)},
          {"hips", in_view(0.01 * m.buttock_height_cm)},
          {"thigh", in_view(0.01 * m.crotch_height_cm - thigh_below_crotch_m)},
          {"upper_arm", in_view(upper_arm_height_m)},
          {"height", in_view(stature_m) && in_view(0)}};
}

}  // namespace

void SimulatorOptions::Check() const {
  if (frames <= 0) ThrowInputError("--frames", "must be a positive number of frames");
  if (!(fps > 0)) ThrowInputError("simulator options", "fps must be positive");
  if (!(camera_distance_min_m > 0 && camera_distance_min_m <= camera_distance_max_m &&
        camera_height_min_m <= camera_height_max_m && min_edge_margin_px >= 0)) {
    ThrowInputError(
        "simulator options",
        "camera distance/height ranges must be ordered and positive, min_edge_margin_px >= 0");
  }
  camera.Check("simulator camera");
  if (scene.wall_distance_m < kMinWallDistanceM) {
    ThrowInputError("--wall-distance", "must be at least " + Metres(kMinWallDistanceM) +
                                           ": a nearer wall would cut the subject's back");
  }
  if (!(wall_clearance_m >= 0)) ThrowInputError("--wall-distance", "must be >= 0");
  if (framing != "full" && framing != "upper")
    ThrowInputError("--framing " + framing, "expected 'full' or 'upper'");
  if (clothing != "none" && clothing != "loose")
    ThrowInputError("--clothing " + clothing, "expected 'none' or 'loose'");
  if (!(upper_distance_min_m > 0 && upper_distance_min_m <= upper_distance_max_m &&
        upper_height_min_fraction > 0 && upper_height_min_fraction <= upper_height_max_fraction &&
        upper_height_max_fraction <= 1)) {
    ThrowInputError("simulator options",
                    "upper framing ranges must be ordered and positive, height fractions <= 1");
  }
  if (!(second_person_min_behind_m > 0 &&
        second_person_min_behind_m <= second_person_max_behind_m && second_person_min_side_m >= 0 &&
        second_person_min_side_m <= second_person_max_side_m &&
        second_person_wall_clearance_m >= 0 && background_tolerance_m >= 0)) {
    ThrowInputError("simulator options",
                    "second-person ranges must be ordered and positive, tolerances >= 0");
  }
  if (second_person &&
      scene.wall_distance_m < second_person_min_behind_m + second_person_wall_clearance_m) {
    ThrowInputError("--second-person",
                    "needs a wall at least " +
                        Metres(second_person_min_behind_m + second_person_wall_clearance_m) +
                        " behind the subject (--wall-distance)");
  }
  if (!(walk_speed_mps > 0 && away_s >= 0 && leave_margin_m >= 0 && landmark_occlusion_m > 0 &&
        min_landmarks_seen_fraction >= 0 && min_landmarks_seen_fraction <= 1)) {
    ThrowInputError("simulator options",
                    "walking speed and occlusion depth must be positive, away time and margin "
                    ">= 0, the seen fraction in [0, 1]");
  }
  if (leave_at_frame >= frames)
    ThrowInputError("--leave-view", "must be a frame of the sequence (0 to frames - 1)");
  if (cross_at_frame >= frames)
    ThrowInputError("--crossing", "must be a frame of the sequence (0 to frames - 1)");
  // The crosser passes at least 0.8 m before a camera 2.3 m or more from the subject.
  if (cross_at_frame >= 0 && !(crossing_front_m > 0 && crossing_front_m <= 1.5))
    ThrowInputError("--crossing", "crossing_front_m must be in (0, 1.5] m");
  if (leaves_or_is_crossed() && framing != "full")
    ThrowInputError("--leave-view/--crossing", "need the full-body framing");
  clothing_options.Check();
  motion_options.Check();
  subject.Check();
  scene.Check();
  kinect.Check();
}

std::uint64_t SimulatorSubSeed(std::uint64_t seed, std::uint64_t stream) {
  return SubSeed(seed, stream);
}
std::uint64_t SimulatedSubjectSeed(const SimulatorOptions& options) { return SubjectSeed(options); }

KinectNoiseOptions SensorNoiseOptions(const SimulatorOptions& options) {
  KinectNoiseOptions k = options.kinect;
  if (!options.noise) {
    k.edge_bleeding = k.lateral_noise = k.axial_noise = false;
    k.quantization = k.grazing_dropout = k.projector_shadows = false;
    k.range_limits = k.random_holes = false;
  }
  return k;
}

Eigen::VectorXd PoseInCamera(const Eigen::VectorXd& pose_in_model,
                             const Eigen::Isometry3d& camera_from_model,
                             const Eigen::Vector3d& root_rest_head) {
  // x_cam = R (E_w (x - t0) + t0 + T_w) + t = (R E_w)(x - t0) + t0 + [R (t0 + T_w) + t - t0].
  Eigen::VectorXd pose = pose_in_model;
  const Eigen::Matrix3d rotation = camera_from_model.linear();
  const Eigen::Matrix3d root =
      rotation * EulerToMatrix(EulerOrder::kYXZ, pose_in_model.segment<3>(3));
  pose.segment<3>(3) = MatrixToEuler(EulerOrder::kYXZ, root);
  pose.head<3>() = rotation * (root_rest_head + pose_in_model.head<3>()) +
                   camera_from_model.translation() - root_rest_head;
  return pose;
}

void SimulateSequence(const BodyModel& base_model, const std::string& model_spec,
                      const SimulatorOptions& options, const std::string& folder,
                      const std::function<void(int, int)>& progress,
                      const std::function<bool()>& stop) {
  options.Check();
  // Replaces only a previous sequence (its sequence.json); a failure leaves nothing half written.
  StagedFolder output(folder, "sequence.json");
  const fs::path& staging = output.path();

  // --- subject, motion, camera, scene ---
  const Subject subject = MakeSubject(base_model, options.subject, SubjectSeed(options));
  const BodyModel model = ModelOfSubject(base_model, subject);
  const Motion motion =
      MotionFromSpec(options.motion, model, options.frames, options.fps, options.motion_options);
  // The rendered surface: the body, or its loose layer (same skeleton, joints and weights). The
  // layer's seed follows the subject's, so the same person wears the same clothes.
  const bool loose = options.clothing == "loose";
  BodyModel layer_model;
  if (loose) {
    layer_model = model;
    layer_model.vertex_mean += LooseLayerDisplacement(
        model, subject.shape, options.clothing_options,
        SubSeed(options.subject_seed != 0 ? options.subject_seed : options.seed, kClothingStream));
  }

  Skinner skinner(model);
  skinner.SetShape(subject.shape);
  double sole_y = INFINITY;
  double top_y = -INFINITY;
  for (int i = 0; i < model.num_vertices(); ++i) {
    sole_y = std::min(sole_y, skinner.rest_vertices()[3 * i + 1]);
    top_y = std::max(top_y, skinner.rest_vertices()[3 * i + 1]);
  }
  const Eigen::Isometry3d world_from_model(Eigen::Translation3d(0, -sole_y, 0));
  const Eigen::Vector3d root_rest_head = skinner.rest_joints().head<3>();

  const double stature = top_y - sole_y;
  const bool upper_body = options.framing == "upper";
  std::mt19937_64 camera_rng(SubSeed(options.seed, kCameraStream));
  double distance =
      upper_body ? Draw(camera_rng, options.upper_distance_min_m, options.upper_distance_max_m)
                 : Draw(camera_rng, options.camera_distance_min_m, options.camera_distance_max_m);
  const double height =
      upper_body ? stature * Draw(camera_rng, options.upper_height_min_fraction,
                                  options.upper_height_max_fraction)
                 : Draw(camera_rng, options.camera_height_min_m, options.camera_height_max_m);
  const auto camera_at = [&](double d) {
    return CameraFromWorldLookingAt(Eigen::Vector3d(0, height, d),
                                    Eigen::Vector3d(0, options.look_at_height_m, 0));
  };
  const auto fits = [&](double d) {
    const Eigen::Isometry3d c = camera_at(d);
    const double margin = options.min_edge_margin_px;
    const Eigen::Vector3d top = c * Eigen::Vector3d(0, stature, 0);
    const Eigen::Vector3d sole = c * Eigen::Vector3d(0, 0, 0);
    return top.z() > 0 && sole.z() > 0 && options.camera.Project(top).y() >= margin &&
           options.camera.Project(sole).y() <= options.camera.height - 1 - margin;
  };
  if (options.min_edge_margin_px > 0 && !upper_body)
    for (int step = 0; step < 500 && !fits(distance); ++step) distance += 0.01;
  // Upper body: the row min_edge_margin_px lies atan((cy - margin) / fy) above the optical axis;
  // tilting down by that minus the head top's elevation puts the head top on it.
  const double upper_tilt =
      std::atan((options.camera.cy - options.min_edge_margin_px) / options.camera.fy) -
      std::atan2(stature - height, distance);
  const Eigen::Isometry3d camera_from_world =
      upper_body ? CameraFromWorldAtHeight(height, distance, upper_tilt) : camera_at(distance);
  SceneOptions scene_options = options.scene;
  double reach_m = 0;  // farthest the rendered surface comes towards the wall (-Z), over the motion
  if (options.wall_clearance_m > 0) {
    Skinner reach(loose ? layer_model : model);
    reach.SetShape(subject.shape);
    Eigen::VectorXd surface;
    for (int f = 0; f < motion.num_frames(); ++f) {
      reach.SetPose(motion.poses[f]);
      reach.PoseVertices(surface);
      for (Eigen::Index i = 2; i < surface.size(); i += 3) reach_m = std::max(reach_m, -surface[i]);
    }
    scene_options.wall_distance_m = reach_m + options.wall_clearance_m;
  }
  // Leaving and crossing: the subject's sideways offsets, the crosser, and their paths kept clear
  // of clutter.
  std::mt19937_64 leave_rng(SubSeed(options.seed, kLeaveStream));
  const double leave_side = Draw(leave_rng, 0, 1) < 0.5 ? -1.0 : 1.0;
  const double leave_out_m = HalfViewWidth(options.camera, distance) + options.leave_margin_m;
  const std::vector<double> leave_offsets =
      LeaveOffsets(options, motion.num_frames(), leave_out_m, leave_side);
  if (options.leave_at_frame >= 0) scene_options.path_z_m.push_back(0.0);
  std::optional<Crosser> crosser;
  if (options.cross_at_frame >= 0) {
    crosser = MakeCrosser(base_model, options, motion.num_frames(),
                          HalfViewWidth(options.camera, distance - options.crossing_front_m) +
                              options.leave_margin_m);
    scene_options.path_z_m.push_back(options.crossing_front_m);
  }
  std::optional<SecondPerson> second;
  if (options.second_person) {
    second = MakeSecondPerson(base_model, options, motion.num_frames());
    scene_options.wall_distance_m = std::max(
        scene_options.wall_distance_m, second->behind_m + options.second_person_wall_clearance_m);
  }
  const Scene scene = MakeScene(scene_options, SubSeed(options.seed, kSceneStream));

  // --- writers ---
  SequenceInfo info;
  info.fps = options.fps;
  info.camera = options.camera;
  info.depth_scale = 0.001;
  info.frames = motion.num_frames();
  info.rgb_pattern = options.rgb ? "rgb/%06d.png" : "";
  info.landmarks = options.landmarks ? "landmarks.json" : "";
  SequenceWriter writer(staging.string(), info);
  fs::create_directories(staging / "gt");

  TrackerSimOptions tracker_options = options.tracker;
  tracker_options.seed = SubSeed(options.seed, kTrackerStream);
  TrackerSimulator tracker(TrackerJointNames(), tracker_options);
  LandmarksFile landmarks;
  landmarks.joints = TrackerJointNames();

  KinectNoise kinect(SensorNoiseOptions(options));

  RasterizerOptions raster_options;
  raster_options.render_rgb = options.rgb;
  raster_options.render_normals = true;
  Rasterizer rasterizer(raster_options);
  RenderBuffers buffers;
  Image<std::uint16_t> depth_mm;

  std::vector<MeshView> views(1);
  views[0].triangles = model.triangles;
  views[0].world_from_mesh = world_from_model;
  views[0].object_id = 0;
  views[0].colour = {224, 172, 140};  // a skin tone for the shaded RGB
  views[0].corner_uvs = model.corner_uvs;
  scene.AppendViews(views);
  std::optional<Skinner> layer_skinner;
  Eigen::VectorXd layer_posed;
  if (loose) {
    layer_skinner.emplace(layer_model);
    layer_skinner->SetShape(subject.shape);
  }
  std::optional<Skinner> second_skinner;
  Eigen::VectorXd second_posed;
  std::size_t second_view = 0;
  if (second) {
    second_skinner.emplace(base_model);
    second_skinner->SetShape(second->subject.shape);
    MeshView view;
    view.triangles = base_model.triangles;
    view.world_from_mesh = second->world_from_model;
    view.object_id = static_cast<std::int16_t>(scene.objects.size() + 1);
    view.colour = {90, 110, 150};  // clothes of another colour than the subject's skin
    second_view = views.size();
    views.push_back(view);
  }

  std::optional<Skinner> crosser_skinner;
  Eigen::VectorXd crosser_posed;
  if (crosser) {
    crosser_skinner.emplace(base_model);
    crosser_skinner->SetShape(crosser->subject.shape);
    MeshView view;
    view.triangles = base_model.triangles;
    view.object_id = static_cast<std::int16_t>(views.size());  // after the scene and second
    view.colour = {120, 90, 70};
    views.push_back(view);
  }

  nlohmann::json gt_frames = nlohmann::json::array();
  Eigen::VectorXd posed;
  Eigen::VectorXd joints;
  std::vector<Eigen::Vector3d> joints_in_camera(TrackerJointNames().size());
  const Eigen::Vector3d forward_in_model(0, 0, 1);
  int frames_written = motion.num_frames();
  for (int f = 0; f < motion.num_frames(); ++f) {
    if (stop && stop()) {
      if (f == 0) ThrowInputError(folder, "interrupted before the first frame: nothing written");
      frames_written = f;
      writer.Truncate(f);
      break;
    }
    skinner.SetPose(motion.poses[f]);
    skinner.PoseVertices(posed);
    const Eigen::VectorXd* surface = &posed;
    if (layer_skinner) {
      layer_skinner->SetPose(motion.poses[f]);
      layer_skinner->PoseVertices(layer_posed);
      surface = &layer_posed;
    }
    views[0].vertices =
        std::span<const double>(surface->data(), static_cast<std::size_t>(surface->size()));
    // The subject where they walked to (leaving): their own motion, moved sideways.
    const Eigen::Isometry3d subject_world_from_model =
        Eigen::Translation3d(leave_offsets[static_cast<std::size_t>(f)], 0, 0) * world_from_model;
    const Eigen::Isometry3d subject_camera_from_model =
        camera_from_world * subject_world_from_model;
    views[0].world_from_mesh = subject_world_from_model;
    if (crosser_skinner) {
      crosser_skinner->SetPose(crosser->motion.poses[f]);
      crosser_skinner->PoseVertices(crosser_posed);
      views.back().vertices = std::span<const double>(
          crosser_posed.data(), static_cast<std::size_t>(crosser_posed.size()));
      views.back().world_from_mesh = crosser->WorldFromModel(f, options.crossing_front_m);
    }
    if (second_skinner) {
      second_skinner->SetPose(second->motion.poses[f]);
      second_skinner->PoseVertices(second_posed);
      views[second_view].vertices = std::span<const double>(
          second_posed.data(), static_cast<std::size_t>(second_posed.size()));
    }
    rasterizer.Render(options.camera, camera_from_world, views, buffers);
    kinect.Apply(buffers, options.camera,
                 SubSeed(options.seed, kNoiseStream + static_cast<std::uint64_t>(f) * 16),
                 depth_mm);
    if (options.remove_background)
      RemoveBackground(buffers, info.depth_scale, options.background_tolerance_m, depth_mm);
    writer.WriteDepth(f, depth_mm);
    if (options.rgb) writer.WriteRgb(f, buffers.rgb);

    skinner.LandmarkJacobians(joints, nullptr, nullptr);
    nlohmann::json joints_json = nlohmann::json::object();
    for (std::size_t j = 0; j < joints_in_camera.size(); ++j) {
      joints_in_camera[j] = subject_camera_from_model * Eigen::Vector3d(joints.segment<3>(3 * j));
      joints_json[TrackerJointNames()[j]] = Vec3Json(joints_in_camera[j]);
    }
    const Eigen::Vector3d forward_in_camera =
        subject_camera_from_model.linear() * skinner.bone_rotation(0) * forward_in_model;
    const bool faces_away = FacesAwayFromCamera(forward_in_camera);
    if (options.landmarks) {
      LandmarksFrame frame;
      tracker.Track(f, joints_in_camera, faces_away, frame);
      if (options.leaves_or_is_crossed())
        DropUnseenLandmarks(options, buffers, joints_in_camera, frame);
      landmarks.frames.push_back(std::move(frame));
    }
    const Eigen::VectorXd pose_cam =
        PoseInCamera(motion.poses[f], subject_camera_from_model, root_rest_head);
    gt_frames.push_back(
        {{"index", f},
         {"joints_camera", joints_json},
         {"pose", std::vector<double>(pose_cam.data(), pose_cam.data() + pose_cam.size())},
         {"faces_away", faces_away},
         {"landmarks_swapped", options.landmarks && tracker.swapped()}});
    if (options.leaves_or_is_crossed()) {
      int subject_pixels = 0;
      const std::int16_t* ids = buffers.object_id.data();
      for (std::size_t i = 0; i < buffers.object_id.size(); ++i) subject_pixels += ids[i] == 0;
      gt_frames.back()["subject_pixels"] = subject_pixels;
      gt_frames.back()["subject_visible"] =
          VisibleShare(options, buffers, subject_camera_from_model, *surface);
      gt_frames.back()["side_offset_m"] = leave_offsets[static_cast<std::size_t>(f)];
    }
    if (progress) progress(f + 1, motion.num_frames());
  }
  if (options.landmarks) writer.WriteLandmarks(landmarks);

  // --- ground truth ---
  BodyMeasurer measurer(model);
  const Measurements truth = measurer.Measure(subject.shape);
  nlohmann::json shape_json = nlohmann::json::object();
  for (int k = 0; k < model.num_shapes(); ++k)
    shape_json[model.blendshape_names[k]] = subject.shape[k];
  const auto rest_landmark_height = [&](const char* name) {
    const int index = model.FindLandmark(name);
    if (index < 0) return static_cast<double>(NAN);
    const Landmark& l = model.landmarks[static_cast<std::size_t>(index)];
    return (l.mean + l.basis * subject.shape).y() - sole_y;
  };
  nlohmann::json furniture_json = nlohmann::json::array();
  for (const FurniturePiece& piece : scene.furniture) {
    furniture_json.push_back({{"kind", piece.kind},
                              {"base_centre_m", Vec3Json(piece.base_centre)},
                              {"yaw_rad", piece.yaw_rad},
                              {"radius_m", piece.radius_m},
                              {"gap_m", piece.gap_m}});
  }
  nlohmann::json second_json = nullptr;
  if (second) {
    second_json = {{"motion", "walk"},
                   {"behind_m", second->behind_m},
                   {"side_m", second->side_m},
                   {"yaw_rad", second->yaw_rad},
                   {"height_cm", 100 * second->height_m},
                   {"world_from_model", MatrixJson(second->world_from_model.matrix())}};
  }
  nlohmann::json scene_json = {
      {"wall_distance_m", scene_options.wall_distance_m},
      {"wall_clearance_m", options.wall_clearance_m > 0
                               ? nlohmann::json(scene_options.wall_distance_m - reach_m)
                               : nlohmann::json(nullptr)},
      {"clutter_count", scene_options.clutter_count},
      {"furniture", furniture_json},
      {"second_person", second_json},
      {"leave_view", options.leave_at_frame < 0
                         ? nlohmann::json(nullptr)
                         : nlohmann::json{{"at_frame", options.leave_at_frame},
                                          {"side", leave_side},
                                          {"out_m", leave_out_m},
                                          {"walk_speed_mps", options.walk_speed_mps},
                                          {"away_s", options.away_s}}},
      {"crossing", !crosser ? nlohmann::json(nullptr)
                            : nlohmann::json{{"at_frame", options.cross_at_frame},
                                             {"front_m", options.crossing_front_m},
                                             {"direction", crosser->direction},
                                             {"far_x_m", crosser->far_x_m},
                                             {"height_cm", 100 * crosser->height_m}}},
      {"remove_background", options.remove_background},
      {"framing", options.framing},
      {"sites_in_view",
       SitesInView(
           truth,
           0.5 * (rest_landmark_height("left_shoulder") + rest_landmark_height("left_elbow")),
           stature, options.camera, camera_from_world, MeasureOptions{}.thigh_below_crotch_m)},
      {"clothing", options.clothing}};
  if (loose) {
    scene_json["clothing_offset_cm"] = {100 * options.clothing_options.min_offset_m,
                                        100 * options.clothing_options.max_offset_m};
  }
  nlohmann::json gt = {
      {"format", "bodies-gt/1"},
      {"model", model_spec},
      {"basis", model.basis_name},
      {"subject",
       {{"kind", options.subject.kind},
        {"seed", options.subject_seed != 0 ? options.subject_seed : options.seed},
        {"displacement_bumps", options.subject.bumps},
        {"displacement_max_mm", 1000.0 * subject.displacement.cwiseAbs().maxCoeff()}}},
      {"shape", shape_json},
      {"measurements_cm", MeasurementsToJson(truth)},
      {"landmarks_cm", LandmarkHeightsToJson(truth)},
      {"motion", options.motion},
      {"fps", options.fps},
      {"camera",
       {{"camera_from_world", MatrixJson(camera_from_world.matrix())},
        {"world_from_model", MatrixJson(world_from_model.matrix())},
        {"distance_m", distance},
        {"height_m", height}}},
      {"scene", scene_json},
      {"noise", NoiseJson(options)},
      {"tracker",
       {{"enabled", options.landmarks},
        {"bias_min_m", tracker_options.bias_min_m},
        {"bias_max_m", tracker_options.bias_max_m},
        {"noise_sigma_m", tracker_options.noise_sigma_m},
        {"dropout_probability", tracker_options.dropout_probability},
        {"outlier_probability", tracker_options.outlier_probability},
        {"swap_start_probability", tracker_options.swap_start_probability}}},
      {"frames", gt_frames}};
  if (frames_written < motion.num_frames()) {
    gt["interrupted"] = true;
    gt["frames_planned"] = motion.num_frames();
  }
  if (loose) {
    BodyMeasurer outer_measurer(layer_model);
    gt["measurements_outer_cm"] = MeasurementsToJson(outer_measurer.Measure(subject.shape));
  }
  WriteFileAtomically((staging / "gt" / "gt.json").string(), gt.dump(1));
  WriteObj((staging / "gt" / "body_rest.obj").string(), model, skinner.rest_vertices());

  output.Publish();
}

}  // namespace bodies
