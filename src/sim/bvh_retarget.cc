#include "sim/bvh_retarget.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/rotation.h"

namespace bodies {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr const char* kHipBone = "pelvis";

// Bones whose mapping the retargeting cannot do without: the hips carry the trajectory and
// the legs give the scale.
constexpr const char* kLegBones[] = {"thigh_l", "calf_l", "foot_l"};

Eigen::Vector3d At(const Eigen::VectorXd& stacked, int index) {
  return stacked.segment<3>(3 * index);
}

// Shifts each angle by whole turns to be nearest to the previous frame's, so that angles stay
// continuous where MatrixToEuler wraps at +-pi.
void Unwrap(Eigen::Vector3d& angles, const Eigen::Vector3d& previous) {
  for (int a = 0; a < 3; ++a) angles[a] -= kTwoPi * std::round((angles[a] - previous[a]) / kTwoPi);
}

// World rotations and positions of every BVH joint at fractional frame `position` (local
// rotations interpolated by slerp, translations linearly).
void InterpolatedWorldPose(const BvhClip& clip, double position,
                           std::vector<Eigen::Matrix3d>& rotations,
                           std::vector<Eigen::Vector3d>& positions) {
  const int last = clip.num_frames() - 1;
  const int f0 = std::clamp(static_cast<int>(std::floor(position)), 0, last);
  const int f1 = std::min(f0 + 1, last);
  const double a = std::clamp(position - f0, 0.0, 1.0);
  rotations.resize(clip.joints.size());
  positions.resize(clip.joints.size());
  for (std::size_t j = 0; j < clip.joints.size(); ++j) {
    const int k = static_cast<int>(j);
    const Eigen::Quaterniond q0(clip.LocalRotation(k, f0));
    const Eigen::Quaterniond q1(clip.LocalRotation(k, f1));
    const Eigen::Matrix3d local = q0.slerp(a, q1).toRotationMatrix();
    const Eigen::Vector3d translation =
        (1.0 - a) * clip.LocalTranslation(k, f0) + a * clip.LocalTranslation(k, f1);
    const int parent = clip.joints[j].parent;
    if (parent < 0) {
      rotations[j] = local;
      positions[j] = translation;
    } else {
      rotations[j] = rotations[parent] * local;
      positions[j] = positions[parent] + rotations[parent] * translation;
    }
  }
}

// How one of our bones follows the clip.
struct BoneLink {
  int bvh = -1;  // mapped BVH joint, -1: stays at rest
  Eigen::Matrix3d correction =
      Eigen::Matrix3d::Identity();  // C: our rest direction -> BVH reference
};

}  // namespace

void BvhRetargetOptions::Check() const {
  if (start_frame < 0) ThrowInputError("bvh options", "start_frame must be >= 0");
  if (!(max_lead_in_rate_rad_s >= 0.0)) {
    ThrowInputError("bvh options", "max_lead_in_rate_rad_s must be >= 0");
  }
}

int FirstRetargetedFrame(const BvhClip& clip, const BvhRetargetOptions& options) {
  options.Check();
  if (options.start_frame >= clip.num_frames()) {
    ThrowInputError(clip.source, "start frame " + std::to_string(options.start_frame) +
                                     " is past the clip's " + std::to_string(clip.num_frames()) +
                                     " frames");
  }
  if (options.max_lead_in_rate_rad_s <= 0.0) return options.start_frame;
  const double max_step_rad = options.max_lead_in_rate_rad_s * clip.frame_time_s;
  const int num_joints = static_cast<int>(clip.joints.size());
  int frame = options.start_frame;
  for (; frame + 1 < clip.num_frames(); ++frame) {
    double step_rad = 0;
    for (int j = 0; j < num_joints; ++j) {
      if (clip.joints[j].end_site) continue;
      const Eigen::Matrix3d change =
          clip.LocalRotation(j, frame).transpose() * clip.LocalRotation(j, frame + 1);
      step_rad = std::max(step_rad, Eigen::AngleAxisd(change).angle());
    }
    if (step_rad <= max_step_rad) break;
  }
  return frame;
}

const std::vector<std::pair<std::string, std::string>>& BvhBoneNameTable() {
  static const std::vector<std::pair<std::string, std::string>> table = {
      // CMU, cgspeed "Daz-friendly" conversion (Poser names). rButtock / lButtock sit between
      // the hip and the thighs and never move: left unmapped, as are the eyes and fingers.
      {"hip", "pelvis"},
      {"abdomen", "spine_01"},
      {"chest", "spine_03"},
      {"neck", "neck_01"},
      {"head", "head"},
      {"lCollar", "clavicle_l"},
      {"lShldr", "upperarm_l"},
      {"lForeArm", "lowerarm_l"},
      {"lHand", "hand_l"},
      {"rCollar", "clavicle_r"},
      {"rShldr", "upperarm_r"},
      {"rForeArm", "lowerarm_r"},
      {"rHand", "hand_r"},
      {"lThigh", "thigh_l"},
      {"lShin", "calf_l"},
      {"lFoot", "foot_l"},
      {"rThigh", "thigh_r"},
      {"rShin", "calf_r"},
      {"rFoot", "foot_r"},
      // Bandai Namco Research Motion Dataset (joint_Root is a fixed ground-level root: unmapped).
      {"Hips", "pelvis"},
      {"Spine", "spine_01"},
      {"Chest", "spine_03"},
      {"Neck", "neck_01"},
      {"Head", "head"},
      {"Shoulder_L", "clavicle_l"},
      {"UpperArm_L", "upperarm_l"},
      {"LowerArm_L", "lowerarm_l"},
      {"Hand_L", "hand_l"},
      {"Shoulder_R", "clavicle_r"},
      {"UpperArm_R", "upperarm_r"},
      {"LowerArm_R", "lowerarm_r"},
      {"Hand_R", "hand_r"},
      {"UpperLeg_L", "thigh_l"},
      {"LowerLeg_L", "calf_l"},
      {"Foot_L", "foot_l"},
      {"Toes_L", "ball_l"},
      {"UpperLeg_R", "thigh_r"},
      {"LowerLeg_R", "calf_r"},
      {"Foot_R", "foot_r"},
      {"Toes_R", "ball_r"},
  };
  return table;
}

Motion RetargetBvh(const BvhClip& clip, const BodyModel& model, int frames, double fps,
                   const BvhRetargetOptions& options) {
  if (frames < 1) ThrowInputError(clip.source, "frame count must be at least 1");
  if (!(fps > 0.0 && std::isfinite(fps))) ThrowInputError(clip.source, "fps must be positive");
  const int first_frame = FirstRetargetedFrame(clip, options);
  const Skeleton& skeleton = model.skeleton;
  const int num_bones = skeleton.size();
  std::vector<BoneLink> links(static_cast<std::size_t>(num_bones));
  for (const auto& [bvh_name, bone_name] : BvhBoneNameTable()) {
    const int bvh = clip.Find(bvh_name);
    const int bone = skeleton.Find(bone_name);
    if (bvh >= 0 && bone >= 0) links[bone].bvh = bvh;
  }
  const auto bvh_of = [&](const char* name) {
    const int bone = skeleton.Find(name);
    return bone < 0 ? -1 : links[bone].bvh;
  };
  const int hip_bone = skeleton.Find(kHipBone);
  if (hip_bone < 0 || links[hip_bone].bvh < 0) {
    ThrowInputError(clip.source,
                    "no joint maps onto the model's '" + std::string(kHipBone) + "' bone");
  }
  for (const char* name : kLegBones) {
    if (bvh_of(name) < 0)
      ThrowInputError(clip.source,
                      std::string("no joint maps onto the model's '") + name + "' bone");
  }

  // Reference pose of the clip: its zero pose (OFFSETs only). Ours: the rest pose, mean shape.
  std::vector<Eigen::Matrix3d> reference_rotations;
  std::vector<Eigen::Vector3d> reference_positions;
  clip.WorldPose(-1, reference_rotations, reference_positions);
  const Eigen::VectorXd& rest = model.joint_mean;
  std::vector<std::vector<int>> children(static_cast<std::size_t>(num_bones));
  for (int j = 1; j < num_bones; ++j) children[skeleton.parent[j]].push_back(j);

  for (int j = 0; j < num_bones; ++j) {
    BoneLink& link = links[j];
    if (link.bvh < 0) continue;
    // Follow the chain of children nearest to each tail until a mapped bone: its head (and its
    // BVH joint) ends the segment whose direction we align (spine_01 -> spine_03 over spine_02).
    int end = -1;
    for (int d = j; end < 0;) {
      int next = -1;
      double nearest = std::numeric_limits<double>::infinity();
      for (const int c : children[d]) {
        const double distance = (At(rest, c) - skeleton.tail_mean[d]).norm();
        if (distance < nearest) {
          nearest = distance;
          next = c;
        }
      }
      if (next < 0) break;
      if (links[next].bvh >= 0) end = next;
      d = next;
    }
    Eigen::Vector3d ours;
    Eigen::Vector3d theirs = Eigen::Vector3d::Zero();
    if (end >= 0) {
      ours = At(rest, end) - At(rest, j);
      theirs = reference_positions[links[end].bvh] - reference_positions[link.bvh];
    } else {
      // A chain end (hand, head, toes): our tail against the mean of the BVH joint's children.
      ours = skeleton.tail_mean[j] - At(rest, j);
      int count = 0;
      for (std::size_t k = 0; k < clip.joints.size(); ++k) {
        if (clip.joints[k].parent != link.bvh) continue;
        theirs += reference_positions[k] - reference_positions[link.bvh];
        ++count;
      }
      if (count == 0) continue;  // no direction to align: keep C = identity
    }
    link.correction = Eigen::Quaterniond::FromTwoVectors(ours, theirs).toRotationMatrix();
  }

  // The clip's body frame in its reference pose (columns: the person's left, up, forward), and
  // the scales that take its lengths (in its units) to ours.
  const int hips = links[hip_bone].bvh;
  const int head_bvh = bvh_of("head") >= 0 ? bvh_of("head") : bvh_of("neck_01");
  Eigen::Vector3d left = reference_positions[bvh_of("thigh_l")] -
                         reference_positions[bvh_of("thigh_r") >= 0 ? bvh_of("thigh_r") : hips];
  Eigen::Vector3d up =
      head_bvh >= 0 ? Eigen::Vector3d(reference_positions[head_bvh] - reference_positions[hips])
                    : Eigen::Vector3d::UnitY();
  left.normalize();
  const Eigen::Vector3d forward = left.cross(up).normalized();
  up = forward.cross(left);
  Eigen::Matrix3d body_frame;
  body_frame << left, up, forward;
  const auto leg_length = [&](const auto& position_of) {
    return (position_of("calf_l") - position_of("thigh_l")).norm() +
           (position_of("foot_l") - position_of("calf_l")).norm();
  };
  const double our_leg =
      leg_length([&](const char* name) { return At(rest, skeleton.Find(name)); });
  const double their_leg =
      leg_length([&](const char* name) { return reference_positions[bvh_of(name)]; });
  if (!(their_leg > 0.0 && our_leg > 0.0)) ThrowInputError(clip.source, "legs of zero length");
  const double scale = our_leg / their_leg;
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& p : reference_positions) lowest = std::min(lowest, p.y());
  const double standing_hip_height = reference_positions[hips].y() - lowest;

  Motion motion;
  motion.fps = fps;
  motion.poses.assign(static_cast<std::size_t>(frames), Eigen::VectorXd::Zero(model.pose_size()));
  std::vector<Eigen::Matrix3d> rotations;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Matrix3d> posed(static_cast<std::size_t>(num_bones));
  std::vector<Eigen::Vector3d> heads(static_cast<std::size_t>(num_bones));
  Eigen::Vector3d start_hips = Eigen::Vector3d::Zero();
  for (int i = 0; i < frames; ++i) {
    const double position = first_frame + i / (fps * clip.frame_time_s);
    InterpolatedWorldPose(clip, position, rotations, positions);
    if (i == 0) start_hips = positions[hips];
    Eigen::VectorXd& pose = motion.poses[static_cast<std::size_t>(i)];
    const Eigen::VectorXd* previous =
        i > 0 ? &motion.poses[static_cast<std::size_t>(i - 1)] : nullptr;
    const auto delta = [&](int bvh) -> Eigen::Matrix3d {
      return rotations[bvh] * reference_rotations[bvh].transpose();
    };
    // Root: the clip's body frame now, D_hips(t) F_ref, as YXZ Euler.
    posed[0] = delta(hips) * body_frame;
    Eigen::Vector3d root_angles = MatrixToEuler(EulerOrder::kYXZ, posed[0]);
    if (previous) Unwrap(root_angles, previous->segment<3>(3));
    pose.segment<3>(3) = root_angles;
    posed[0] = EulerToMatrix(EulerOrder::kYXZ, root_angles);
    heads[0] = At(rest, 0);
    for (int j = 1; j < num_bones; ++j) {
      const int parent = skeleton.parent[j];
      posed[j] = posed[parent];
      heads[j] = heads[parent] + posed[parent] * (At(rest, j) - At(rest, parent));
      const int column = PoseColumn(model, j);
      if (links[j].bvh < 0 || column < 0) continue;
      const Eigen::Matrix3d target = delta(links[j].bvh) * links[j].correction;  // M = D(t) C
      Eigen::Vector3d angles =
          EulerForRelativeRotation(model, j, posed[parent].transpose() * target);
      if (previous) Unwrap(angles, previous->segment<3>(column));
      pose.segment<3>(column) = angles;
      const Eigen::Matrix3d& rest_rotation = skeleton.rest_rotation[j];
      posed[j] = posed[parent] * rest_rotation * EulerToMatrix(EulerOrder::kXYZ, angles) *
                 rest_rotation.transpose();
    }
    // Translation puts our hip bone's head where the scaled clip puts its hips (heads[] were
    // computed with zero translation, which moves every head by the same vector).
    Eigen::Vector3d target = At(rest, hip_bone);
    target.y() += scale * (positions[hips].y() - standing_hip_height);
    if (!options.in_place) {
      target.x() += scale * (positions[hips].x() - start_hips.x());
      target.z() += scale * (positions[hips].z() - start_hips.z());
    }
    pose.head<3>() = target - heads[hip_bone];
  }
  return motion;
}

}  // namespace bodies
