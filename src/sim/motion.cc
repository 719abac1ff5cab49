#include "sim/motion.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/rotation.h"
#include "io/bvh_reader.h"
#include "sim/bvh_retarget.h"

namespace bodies {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;
// Below this |sin| between two directions a swing axis is undefined: no swing.
constexpr double kParallelSine = 1e-9;

const Eigen::Vector3d kUp = Eigen::Vector3d::UnitY();
const Eigen::Vector3d kForward = Eigen::Vector3d::UnitZ();

void CheckFramesAndFps(int frames, double fps) {
  if (frames < 1)
    ThrowInputError("motion", "frame count must be at least 1, got " + std::to_string(frames));
  if (!(fps > 0.0 && std::isfinite(fps))) ThrowInputError("motion", "fps must be positive");
}

// Writes bone rotations into one pose vector; bones the model lacks or does not track are skipped.
class PoseWriter {
 public:
  explicit PoseWriter(const BodyModel& model) : model_(model) {}

  int Bone(const std::string& name) const { return model_.skeleton.Find(name); }
  // Sets the named bone's rotation relative to its parent, in model axes.
  void SetRelative(Eigen::VectorXd& pose, const std::string& name,
                   const Eigen::Matrix3d& relative) const {
    const int bone = Bone(name);
    if (bone < 0) return;
    const int column = PoseColumn(model_, bone);
    if (column < 0) return;
    pose.segment<3>(column) = EulerForRelativeRotation(model_, bone, relative);
  }
  // Rest direction of the named bone, or `fallback` when the model lacks it.
  Eigen::Vector3d Direction(const std::string& name, const Eigen::Vector3d& fallback) const {
    const int bone = Bone(name);
    return bone < 0 ? fallback : RestBoneDirection(model_, bone);
  }

 private:
  const BodyModel& model_;
};

// The two sides: suffix and the sign of +X on that side (the person's left is +X).
struct Side {
  const char* suffix;
  double lateral_sign;
};
constexpr Side kSides[] = {{"_l", 1.0}, {"_r", -1.0}};

std::string Named(const char* bone, const Side& side) { return std::string(bone) + side.suffix; }

// Elevation of a (rest) arm direction above horizontal in the body's frontal plane.
double FrontalElevation(const Eigen::Vector3d& direction) {
  return std::atan2(direction.y(), std::abs(direction.x()));
}

// Raises an arm sideways in the frontal plane: rotation about the forward axis (+Z) that lifts
// the arm on the `side`, by `angle` (positive raises).
Eigen::Matrix3d SidewaysRaise(const Side& side, double angle) {
  return Eigen::AngleAxisd(side.lateral_sign * angle, kForward).toRotationMatrix();
}

// 0 -> 1 -> 0 over one period of `phase` (radians): the profile of a raise and lowering.
double RaiseProfile(double phase) { return 0.5 * (1.0 - std::cos(phase)); }

// Aims the named bone along `direction` (model axes) by the smallest swing of its rest
// direction, given `parent`, its parent's posed rotation relative to rest (model axes, below the
// root rotation). Returns the bone's own (parent * relative), for its children.
Eigen::Matrix3d AimBone(const PoseWriter& writer, Eigen::VectorXd& pose, const std::string& name,
                        const Eigen::Vector3d& direction, const Eigen::Matrix3d& parent) {
  const Eigen::Vector3d rest = writer.Direction(name, direction);
  const Eigen::Vector3d toward = parent.transpose() * direction.normalized();
  const double angle = std::atan2(rest.cross(toward).norm(), rest.dot(toward));
  const Eigen::Matrix3d relative = SwingToward(rest, toward, angle);
  writer.SetRelative(pose, name, relative);
  return parent * relative;
}

Motion EmptyMotion(const BodyModel& model, int frames, double fps) {
  Motion motion;
  motion.fps = fps;
  motion.poses.assign(static_cast<std::size_t>(frames), Eigen::VectorXd::Zero(model.pose_size()));
  return motion;
}

}  // namespace

void ProceduralMotionOptions::Check() const {
  if (turn_arm_cycles < 0) ThrowInputError("motion options", "turn_arm_cycles must be >= 0");
  if (!(std::isfinite(turn_start_rad) && std::isfinite(turn_rad)))
    ThrowInputError("motion options", "turn_start_rad and turn_rad must be finite");
  if (!(walk_stride_hz > 0.0)) ThrowInputError("motion options", "walk_stride_hz must be positive");
  if (!(arms_cycle_s > 0.0)) ThrowInputError("motion options", "arms_cycle_s must be positive");
  if (!(arms_wave_hz >= 0.0)) ThrowInputError("motion options", "arms_wave_hz must be >= 0");
  if (!(sway_rad >= 0.0 && sway_hz >= 0.0 && std::isfinite(apose_arm_elevation_rad) &&
        std::isfinite(psi_upper_arm_elevation_rad))) {
    ThrowInputError("motion options", "sway must be >= 0 and the arm elevations finite");
  }
}

int PoseColumn(const BodyModel& model, int bone) {
  const auto it = std::lower_bound(model.tracked_bones.begin(), model.tracked_bones.end(), bone);
  if (it == model.tracked_bones.end() || *it != bone) return -1;
  return 6 + 3 * static_cast<int>(it - model.tracked_bones.begin());
}

Eigen::Vector3d RestBoneDirection(const BodyModel& model, int bone) {
  return model.skeleton.rest_rotation[bone].col(1);
}

Eigen::Vector3d EulerForRelativeRotation(const BodyModel& model, int bone,
                                         const Eigen::Matrix3d& relative) {
  const Eigen::Matrix3d& rest = model.skeleton.rest_rotation[bone];
  return MatrixToEuler(EulerOrder::kXYZ, rest.transpose() * relative * rest);
}

Eigen::Matrix3d SwingToward(const Eigen::Vector3d& direction, const Eigen::Vector3d& toward,
                            double angle) {
  const Eigen::Vector3d axis = direction.cross(toward);
  const double sine = axis.norm();
  if (sine < kParallelSine) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, axis / sine).toRotationMatrix();
}

Motion MakeTurnMotion(const BodyModel& model, int frames, double fps,
                      const ProceduralMotionOptions& options) {
  CheckFramesAndFps(frames, fps);
  options.Check();
  Motion motion = EmptyMotion(model, frames, fps);
  const PoseWriter writer(model);
  const double last = std::max(1, frames - 1);
  for (int i = 0; i < frames; ++i) {
    const double progress = i / last;  // 0 .. 1 over the sequence
    Eigen::VectorXd& pose = motion.poses[static_cast<std::size_t>(i)];
    // Root yaw (YXZ: yaw first) about +Y: a full turn by default.
    pose[3] = options.turn_start_rad + options.turn_rad * progress;
    const double raise = RaiseProfile(kTwoPi * options.turn_arm_cycles * progress);
    for (const Side& side : kSides) {
      const Eigen::Vector3d arm = writer.Direction(Named("upperarm", side), -kUp);
      const double lift = raise * (options.turn_arm_elevation_rad - FrontalElevation(arm));
      writer.SetRelative(pose, Named("upperarm", side), SidewaysRaise(side, lift));
    }
  }
  return motion;
}

Motion MakeWalkMotion(const BodyModel& model, int frames, double fps,
                      const ProceduralMotionOptions& options) {
  CheckFramesAndFps(frames, fps);
  options.Check();
  Motion motion = EmptyMotion(model, frames, fps);
  const PoseWriter writer(model);
  for (int i = 0; i < frames; ++i) {
    const double phase = kTwoPi * options.walk_stride_hz * i / fps;
    Eigen::VectorXd& pose = motion.poses[static_cast<std::size_t>(i)];
    // The pelvis is lowest when the legs are furthest apart (twice per gait cycle).
    pose[1] = -options.walk_bob_m * RaiseProfile(2.0 * phase);
    for (const Side& side : kSides) {
      // Left leg leads by half a cycle over the right; each arm swings with the opposite leg.
      const double leg_phase = side.lateral_sign > 0 ? phase : phase + M_PI;
      const double swing = std::sin(leg_phase);  // +1: thigh fully forward
      const Eigen::Vector3d thigh = writer.Direction(Named("thigh", side), -kUp);
      const Eigen::Vector3d calf = writer.Direction(Named("calf", side), -kUp);
      writer.SetRelative(pose, Named("thigh", side),
                         SwingToward(thigh, kForward, options.walk_hip_swing_rad * swing));
      // The knee flexes while the leg swings forward (the thigh's angular velocity is positive).
      const double knee = options.walk_knee_bend_rad * std::max(0.0, std::cos(leg_phase));
      writer.SetRelative(pose, Named("calf", side), SwingToward(calf, -kForward, knee));
      const Eigen::Vector3d upper_arm = writer.Direction(Named("upperarm", side), -kUp);
      const Eigen::Vector3d forearm = writer.Direction(Named("lowerarm", side), -kUp);
      writer.SetRelative(pose, Named("upperarm", side),
                         SwingToward(upper_arm, kForward, -options.walk_arm_swing_rad * swing));
      writer.SetRelative(pose, Named("lowerarm", side),
                         SwingToward(forearm, kForward, options.walk_elbow_bend_rad));
    }
  }
  return motion;
}

Motion MakeArmsMotion(const BodyModel& model, int frames, double fps,
                      const ProceduralMotionOptions& options) {
  CheckFramesAndFps(frames, fps);
  options.Check();
  Motion motion = EmptyMotion(model, frames, fps);
  const PoseWriter writer(model);
  for (int i = 0; i < frames; ++i) {
    const double time_s = i / fps;
    const int cycle = static_cast<int>(std::floor(time_s / options.arms_cycle_s));
    const double cycle_phase = kTwoPi * (time_s / options.arms_cycle_s - cycle);
    const Side& side = kSides[cycle % 2];  // left arm, then right arm, alternating
    const double raise = RaiseProfile(cycle_phase);
    const Eigen::Vector3d arm = writer.Direction(Named("upperarm", side), -kUp);
    const double lift = raise * (options.arms_elevation_rad - FrontalElevation(arm));
    Eigen::VectorXd& pose = motion.poses[static_cast<std::size_t>(i)];
    writer.SetRelative(pose, Named("upperarm", side), SidewaysRaise(side, lift));
    // The forearm bends further up (towards the head) and waves about that bend, both scaled by
    // the raise so that it hangs straight at rest.
    const double wave = options.arms_wave_rad * std::sin(kTwoPi * options.arms_wave_hz * time_s);
    writer.SetRelative(pose, Named("lowerarm", side),
                       SidewaysRaise(side, raise * (options.arms_elbow_bend_rad + wave)));
  }
  return motion;
}

Motion MakeScanPoseMotion(const BodyModel& model, ScanPose scan_pose, int frames, double fps,
                          const ProceduralMotionOptions& options) {
  CheckFramesAndFps(frames, fps);
  options.Check();
  Motion motion = EmptyMotion(model, frames, fps);
  const PoseWriter writer(model);
  const double upper_elevation = scan_pose == ScanPose::kA     ? options.apose_arm_elevation_rad
                                 : scan_pose == ScanPose::kPsi ? options.psi_upper_arm_elevation_rad
                                                               : 0.0;
  // The lean pivots about the soles below the root: T = (I - R)(pivot - root head) keeps the
  // pivot in place (posed = R (x - t0) + t0 + T).
  const Eigen::Vector3d root_head = model.joint_mean.head<3>();
  double sole_y = INFINITY;
  for (int v = 0; v < model.num_vertices(); ++v)
    sole_y = std::min(sole_y, model.vertex_mean[3 * v + 1]);
  const Eigen::Vector3d pivot(root_head.x(), sole_y, root_head.z());
  // Three incommensurate rates, so that pitch, roll and arm drift do not move in step.
  constexpr double kRollRate = 0.71, kArmRate = 1.37;
  constexpr double kRollPhase = 1.0, kArmPhase = 2.0;
  const double last = std::max(1, frames - 1);
  for (int i = 0; i < frames; ++i) {
    const double sway_phase = kTwoPi * options.sway_hz * i / fps;
    Eigen::VectorXd& pose = motion.poses[static_cast<std::size_t>(i)];
    const Eigen::Vector3d root(options.turn_start_rad + options.turn_rad * i / last,
                               options.sway_rad * std::sin(sway_phase),
                               options.sway_rad * std::sin(kRollRate * sway_phase + kRollPhase));
    pose.segment<3>(3) = root;
    pose.head<3>() =
        (Eigen::Matrix3d::Identity() - EulerToMatrix(EulerOrder::kYXZ, root)) * (pivot - root_head);
    const double elevation =
        upper_elevation + options.sway_rad * std::sin(kArmRate * sway_phase + kArmPhase);
    for (const Side& side : kSides) {
      const Eigen::Vector3d upper_arm(side.lateral_sign * std::cos(elevation), std::sin(elevation),
                                      0);
      const Eigen::Matrix3d upper =
          AimBone(writer, pose, Named("upperarm", side), upper_arm, Eigen::Matrix3d::Identity());
      AimBone(writer, pose, Named("lowerarm", side), scan_pose == ScanPose::kPsi ? kUp : upper_arm,
              upper);
    }
  }
  return motion;
}

Motion MotionFromSpec(const std::string& spec, const BodyModel& model, int frames, double fps,
                      const ProceduralMotionOptions& options) {
  const std::string bvh_prefix = "bvh:";
  if (spec == "turn") return MakeTurnMotion(model, frames, fps, options);
  if (spec == "walk") return MakeWalkMotion(model, frames, fps, options);
  if (spec == "arms") return MakeArmsMotion(model, frames, fps, options);
  if (spec == "tpose") return MakeScanPoseMotion(model, ScanPose::kT, frames, fps, options);
  if (spec == "apose") return MakeScanPoseMotion(model, ScanPose::kA, frames, fps, options);
  if (spec == "psi") return MakeScanPoseMotion(model, ScanPose::kPsi, frames, fps, options);
  if (spec.rfind(bvh_prefix, 0) == 0) {
    return RetargetBvh(ReadBvh(spec.substr(bvh_prefix.size())), model, frames, fps);
  }
  ThrowInputError("--motion " + spec,
                  "unknown motion (expected turn, walk, arms, tpose, apose, psi or bvh:FILE)");
}

}  // namespace bodies
