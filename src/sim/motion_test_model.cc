#include "sim/motion_test_model.h"

#include <cmath>
#include <string>
#include <vector>

namespace bodies::testing {
namespace {

struct BoneSpec {
  std::string name;
  std::string parent;  // "" for the root
  Eigen::Vector3d head;
  Eigen::Vector3d tail;
  double roll;
};

std::vector<BoneSpec> LeftAndCentreBones() {
  // Metres; Y up, facing +Z, +X the person's left. Shoulder at 1.42 m, arm 45 deg below horizontal.
  const double arm = 0.29 / std::sqrt(2.0);
  const double forearm = 0.26 / std::sqrt(2.0);
  return {
      {"Root", "", {0, 0.95, 0}, {0, 1.0, -0.05}, 0.0},
      {"pelvis", "Root", {0, 0.95, 0}, {0, 1.05, -0.01}, 0.0},
      {"spine_01", "pelvis", {0, 1.05, -0.01}, {0, 1.17, -0.02}, 0.1},
      {"spine_02", "spine_01", {0, 1.17, -0.02}, {0, 1.30, -0.02}, -0.1},
      {"spine_03", "spine_02", {0, 1.30, -0.02}, {0, 1.45, -0.01}, 0.0},
      {"neck_01", "spine_03", {0, 1.45, -0.01}, {0, 1.55, 0.0}, 0.0},
      {"head", "neck_01", {0, 1.55, 0.0}, {0, 1.75, 0.01}, 0.0},
      {"clavicle_l", "spine_03", {0.02, 1.40, 0.02}, {0.17, 1.42, -0.02}, 2.5},
      {"upperarm_l", "clavicle_l", {0.17, 1.42, -0.02}, {0.17 + arm, 1.42 - arm, -0.02}, 0.7},
      {"lowerarm_l",
       "upperarm_l",
       {0.17 + arm, 1.42 - arm, -0.02},
       {0.17 + arm + forearm, 1.42 - arm - forearm, 0.0},
       1.6},
      {"hand_l",
       "lowerarm_l",
       {0.17 + arm + forearm, 1.42 - arm - forearm, 0.0},
       {0.23 + arm + forearm, 1.36 - arm - forearm, 0.01},
       -0.5},
      {"thigh_l", "pelvis", {0.09, 0.93, 0.0}, {0.10, 0.50, 0.0}, 1.9},
      {"calf_l", "thigh_l", {0.10, 0.50, 0.0}, {0.10, 0.08, -0.02}, 0.0},
      {"foot_l", "calf_l", {0.10, 0.08, -0.02}, {0.10, 0.02, 0.10}, 0.2},
      {"ball_l", "foot_l", {0.10, 0.02, 0.10}, {0.10, 0.02, 0.16}, 0.0},
  };
}

}  // namespace

BodyModel MakeStickFigureModel() {
  std::vector<BoneSpec> bones;
  for (const BoneSpec& b : LeftAndCentreBones()) {
    bones.push_back(b);
    const auto right_of = [](const std::string& name) {
      return name.ends_with("_l") ? name.substr(0, name.size() - 2) + "_r" : name;
    };
    if (b.name.ends_with("_l")) {
      const Eigen::Vector3d flip(-1, 1, 1);
      bones.push_back({right_of(b.name), right_of(b.parent), b.head.cwiseProduct(flip),
                       b.tail.cwiseProduct(flip), -b.roll});
    }
  }
  BodyModel model;
  model.name = "stick-figure";
  const int n = static_cast<int>(bones.size());
  model.vertex_mean.resize(3 * n);
  model.joint_mean.resize(3 * n);
  model.weight_offset.push_back(0);
  for (int j = 0; j < n; ++j) {
    const BoneSpec& b = bones[j];
    model.skeleton.bone_names.push_back(b.name);
    model.skeleton.parent.push_back(j == 0 ? -1 : model.skeleton.Find(b.parent));
    model.skeleton.rest_rotation.push_back(BoneFrameFromHeadTailRoll(b.head, b.tail, b.roll));
    model.skeleton.tail_mean.push_back(b.tail);
    model.joint_mean.segment<3>(3 * j) = b.head;
    model.vertex_mean.segment<3>(3 * j) = 0.5 * (b.head + b.tail);
    model.weight_bone.push_back(j);
    model.weight_value.push_back(1.0);
    model.weight_offset.push_back(j + 1);
    if (j > 0) model.tracked_bones.push_back(j);
  }
  const std::vector<std::pair<const char*, const char*>> landmark_bones = {
      {"head", "head"},
      {"neck", "neck_01"},
      {"torso", "spine_02"},
      {"left_shoulder", "upperarm_l"},
      {"left_elbow", "lowerarm_l"},
      {"left_hand", "hand_l"},
      {"right_shoulder", "upperarm_r"},
      {"right_elbow", "lowerarm_r"},
      {"right_hand", "hand_r"},
      {"left_hip", "thigh_l"},
      {"left_knee", "calf_l"},
      {"left_foot", "foot_l"},
      {"right_hip", "thigh_r"},
      {"right_knee", "calf_r"},
      {"right_foot", "foot_r"}};
  for (const auto& [landmark, bone] : landmark_bones) {
    Landmark l;
    l.name = landmark;
    l.bone = model.skeleton.Find(bone);
    l.mean = model.joint_mean.segment<3>(3 * l.bone);
    model.landmarks.push_back(l);
  }
  model.CheckConsistent();
  return model;
}

}  // namespace bodies::testing
