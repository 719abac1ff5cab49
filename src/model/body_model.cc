#include "model/body_model.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"
#include "core/rotation.h"

namespace bodies {

const std::vector<std::string>& TrackerJointNames() {
  static const std::vector<std::string> names = {
      "head",      "neck",           "torso",       "left_shoulder", "left_elbow",
      "left_hand", "right_shoulder", "right_elbow", "right_hand",    "left_hip",
      "left_knee", "left_foot",      "right_hip",   "right_knee",    "right_foot"};
  return names;
}

int Skeleton::Find(const std::string& name) const {
  for (int j = 0; j < size(); ++j) {
    if (bone_names[j] == name) return j;
  }
  return -1;
}

int BodyModel::FindBlendshape(const std::string& wanted) const {
  for (int k = 0; k < num_shapes(); ++k) {
    if (blendshape_names[k] == wanted) return k;
  }
  return -1;
}

int BodyModel::FindLandmark(const std::string& wanted) const {
  for (int k = 0; k < static_cast<int>(landmarks.size()); ++k) {
    if (landmarks[k].name == wanted) return k;
  }
  return -1;
}

Eigen::VectorXd BodyModel::RestVertices(const Eigen::VectorXd& shape) const {
  if (shape.size() == 0 || num_shapes() == 0) return vertex_mean;
  BODIES_CHECK(shape.size() == num_shapes(), "shape vector size");
  return vertex_mean + vertex_basis * shape;
}

Eigen::VectorXd BodyModel::RestJoints(const Eigen::VectorXd& shape) const {
  if (shape.size() == 0 || num_shapes() == 0) return joint_mean;
  BODIES_CHECK(shape.size() == num_shapes(), "shape vector size");
  return joint_mean + joint_basis * shape;
}

double BodyModel::Height(const Eigen::VectorXd& shape) const {
  const Eigen::VectorXd v = RestVertices(shape);
  double lo = INFINITY;
  double hi = -INFINITY;
  for (int i = 0; i < num_vertices(); ++i) {
    lo = std::min(lo, v[3 * i + 1]);
    hi = std::max(hi, v[3 * i + 1]);
  }
  return hi - lo;
}

void BodyModel::CheckConsistent() const {
  const int nv = num_vertices();
  const int nj = num_bones();
  const int ns = num_shapes();
  BODIES_CHECK(vertex_mean.size() == 3 * nv && nv > 0, "vertex_mean size");
  BODIES_CHECK(ns == 0 || (vertex_basis.rows() == 3 * nv && vertex_basis.cols() == ns),
               "vertex_basis size");
  BODIES_CHECK(corner_uvs.empty() || corner_uvs.size() == 3 * triangles.size(), "corner_uvs size");
  for (const auto& t : triangles) {
    BODIES_CHECK(t.minCoeff() >= 0 && t.maxCoeff() < nv, "triangle index out of range");
  }
  BODIES_CHECK(nj > 0 && static_cast<int>(skeleton.parent.size()) == nj &&
                   static_cast<int>(skeleton.rest_rotation.size()) == nj &&
                   static_cast<int>(skeleton.tail_mean.size()) == nj,
               "skeleton sizes");
  BODIES_CHECK(skeleton.parent[0] == -1, "bone 0 must be the root");
  for (int j = 1; j < nj; ++j) {
    BODIES_CHECK(skeleton.parent[j] >= 0 && skeleton.parent[j] < j, "bones must be parent-first");
  }
  BODIES_CHECK(joint_mean.size() == 3 * nj, "joint_mean size");
  BODIES_CHECK(ns == 0 || (joint_basis.rows() == 3 * nj && joint_basis.cols() == ns),
               "joint_basis size");
  BODIES_CHECK(static_cast<int>(weight_offset.size()) == nv + 1 && weight_offset[0] == 0 &&
                   weight_offset[nv] == static_cast<int>(weight_bone.size()) &&
                   weight_bone.size() == weight_value.size(),
               "skinning weight arrays");
  for (int i = 0; i < nv; ++i) {
    double sum = 0;
    BODIES_CHECK(weight_offset[i + 1] > weight_offset[i], "vertex without skinning weights");
    for (int k = weight_offset[i]; k < weight_offset[i + 1]; ++k) {
      BODIES_CHECK(weight_bone[k] >= 0 && weight_bone[k] < nj, "weight bone out of range");
      BODIES_CHECK(weight_value[k] > 0, "non-positive skinning weight");
      sum += weight_value[k];
    }
    BODIES_CHECK(std::abs(sum - 1.0) < 1e-6, "skinning weights must sum to 1");
  }
  int previous = 0;
  for (const int b : tracked_bones) {
    BODIES_CHECK(b > previous && b < nj, "tracked bones must be ascending non-root bones");
    previous = b;
  }
  for (const auto& l : landmarks) {
    BODIES_CHECK(l.bone >= 0 && l.bone < nj, "landmark bone out of range");
    BODIES_CHECK(ns == 0 || (l.basis.rows() == 3 && l.basis.cols() == ns), "landmark basis size");
  }
}

Eigen::VectorXd ShapeFromAssignments(const BodyModel& model,
                                     const std::vector<std::string>& assignments) {
  Eigen::VectorXd shape = Eigen::VectorXd::Zero(model.num_shapes());
  for (const auto& a : assignments) {
    const auto eq = a.find('=');
    if (eq == std::string::npos) ThrowInputError("--shape " + a, "expected NAME=VALUE");
    const std::string name = a.substr(0, eq);
    const int k = model.FindBlendshape(name);
    if (k < 0) ThrowInputError("--shape " + a, "no blendshape named '" + name + "' in this basis");
    double value = 0;
    try {
      std::size_t used = 0;
      value = std::stod(a.substr(eq + 1), &used);
      if (used != a.size() - eq - 1) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      ThrowInputError("--shape " + a, "value is not a number");
    }
    if (!(value >= 0.0 && value <= 1.0))
      ThrowInputError("--shape " + a, "weight must be in [0, 1]");
    shape[k] = value;
  }
  return shape;
}

Eigen::Matrix3d BoneFrameFromHeadTailRoll(const Eigen::Vector3d& head, const Eigen::Vector3d& tail,
                                          double roll) {
  Eigen::Vector3d y = tail - head;
  const double length = y.norm();
  if (!(length > 1e-12)) return Eigen::Matrix3d::Identity();
  y /= length;
  // Smallest rotation taking +Y onto the bone direction (Rodrigues), then roll about the bone.
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d axis = up.cross(y);
  const double s = axis.norm();
  const double c = up.dot(y);
  Eigen::Matrix3d align;
  if (s < 1e-9) {
    align = c > 0 ? Eigen::Matrix3d::Identity() : ElementaryRotation(2, M_PI);
  } else {
    const Eigen::Matrix3d k = Skew(axis / s);
    align = Eigen::Matrix3d::Identity() + s * k + (1 - c) * k * k;
  }
  return align * ElementaryRotation(1, roll);
}

int LimbRootBone(const BodyModel& model, int distal, int proximal) {
  const int num_landmarks = static_cast<int>(model.landmarks.size());
  if (distal < 0 || distal >= num_landmarks || proximal < 0 || proximal >= num_landmarks) return -1;
  const Eigen::Vector3d& proximal_at = model.landmarks[proximal].mean;
  int best = -1;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int bone = model.landmarks[distal].bone; bone >= 0; bone = model.skeleton.parent[bone]) {
    const double distance = (model.joint_mean.segment<3>(3 * bone) - proximal_at).norm();
    if (distance < best_distance) {
      best = bone;
      best_distance = distance;
    }
  }
  return best;
}

std::vector<BodyPart> BodyPartOfBones(const BodyModel& model) {
  std::vector<BodyPart> part(model.num_bones(), BodyPart::kTrunk);
  const struct {
    const char* distal;
    const char* proximal;
    BodyPart part;
  } kLimbs[] = {{"left_elbow", "left_shoulder", BodyPart::kLeftArm},
                {"right_elbow", "right_shoulder", BodyPart::kRightArm},
                {"left_knee", "left_hip", BodyPart::kLeftLeg},
                {"right_knee", "right_hip", BodyPart::kRightLeg}};
  for (const auto& limb : kLimbs) {
    const int root =
        LimbRootBone(model, model.FindLandmark(limb.distal), model.FindLandmark(limb.proximal));
    if (root > 0) part[root] = limb.part;  // never the root bone: that would make all one limb
  }
  // parent[j] < j: one pass in bone order hands each limb down to its descendants.
  for (int bone = 1; bone < model.num_bones(); ++bone) {
    const BodyPart parent = part[model.skeleton.parent[bone]];
    if (parent != BodyPart::kTrunk) part[bone] = parent;
  }
  return part;
}

std::vector<int> DominantBoneOfVertices(const BodyModel& model) {
  std::vector<int> dominant(model.num_vertices(), -1);
  for (int v = 0; v < model.num_vertices(); ++v) {
    double most = 0;
    for (int w = model.weight_offset[v]; w < model.weight_offset[v + 1]; ++w) {
      if (model.weight_value[w] > most) {
        most = model.weight_value[w];
        dominant[v] = model.weight_bone[w];
      }
    }
  }
  return dominant;
}

std::vector<BodyPart> BodyPartOfVertices(const BodyModel& model) {
  const std::vector<BodyPart> bone_part = BodyPartOfBones(model);
  const std::vector<int> dominant = DominantBoneOfVertices(model);
  std::vector<BodyPart> part(model.num_vertices(), BodyPart::kTrunk);
  for (int v = 0; v < model.num_vertices(); ++v) {
    if (dominant[v] >= 0) part[v] = bone_part[dominant[v]];
  }
  return part;
}

}  // namespace bodies
