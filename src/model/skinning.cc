#include "model/skinning.h"

#include <array>

#include "core/error.h"
#include "core/parallel.h"
#include "core/rotation.h"

namespace bodies {
namespace {

// Chunk size for parallel loops over points: below this, threading costs more than it saves
// (measured with bench/skinning_bench: ~1 us per point with Jacobians).
constexpr std::size_t kPointsPerChunk = 512;
// A vertex's influences and their ancestors touch at most this many posed bones.
constexpr int kMaxTouchedBones = 64;

}  // namespace

Skinner::Skinner(const BodyModel& model) : model_(model) {
  model_.CheckConsistent();
  bones_.resize(model.num_bones());
  column_of_bone_.assign(model.num_bones(), -1);
  column_of_bone_[0] = 3;
  for (std::size_t m = 0; m < model.tracked_bones.size(); ++m) {
    column_of_bone_[model.tracked_bones[m]] = 6 + 3 * static_cast<int>(m);
  }
  pose_ = Eigen::VectorXd::Zero(model.pose_size());
  SetShape(Eigen::VectorXd());
}

void Skinner::SetShape(const Eigen::VectorXd& shape) {
  BODIES_CHECK(shape.size() == 0 || shape.size() == model_.num_shapes(), "shape vector size");
  shape_ = shape.size() == 0 ? Eigen::VectorXd::Zero(model_.num_shapes()) : shape;
  rest_vertices_ = model_.RestVertices(shape_);
  rest_joints_ = model_.RestJoints(shape_);
  UpdateSkeleton();
}

void Skinner::SetPose(const Eigen::VectorXd& pose) {
  BODIES_CHECK(pose.size() == model_.pose_size(), "pose vector size");
  pose_ = pose;
  UpdateSkeleton();
}

void Skinner::UpdateSkeleton() {
  const Skeleton& skeleton = model_.skeleton;
  const int nb = skeleton.size();
  const int ns = model_.num_shapes();
  bone_shape_terms_.resize(3 * nb, ns);
  // d p_j / d s, built parent-first; reuses bone_shape_terms_ rows before subtracting M_j JB_j.
  for (int j = 0; j < nb; ++j) {
    PosedBone& bone = bones_[j];
    const Eigen::Vector3d t = rest_joints_.segment<3>(3 * j);
    const int parent = skeleton.parent[j];
    bone.first_column = column_of_bone_[j];
    if (parent < 0) {
      const Eigen::Vector3d angles = pose_.segment<3>(3);
      bone.rotation = EulerToMatrix(EulerOrder::kYXZ, angles);
      bone.axes = EulerAxes(EulerOrder::kYXZ, angles);
      bone.head = t + pose_.head<3>();
      if (ns > 0) bone_shape_terms_.middleRows(0, 3) = model_.joint_basis.middleRows(0, 3);
    } else {
      const PosedBone& up = bones_[parent];
      const Eigen::Matrix3d& rest = skeleton.rest_rotation[j];
      if (bone.first_column >= 0) {
        const Eigen::Vector3d angles = pose_.segment<3>(bone.first_column);
        bone.rotation =
            up.rotation * rest * EulerToMatrix(EulerOrder::kXYZ, angles) * rest.transpose();
        bone.axes = up.rotation * rest * EulerAxes(EulerOrder::kXYZ, angles);
      } else {
        bone.rotation = up.rotation;
        bone.axes.setZero();
      }
      bone.head = up.head + up.rotation * (t - rest_joints_.segment<3>(3 * parent));
      if (ns > 0) {
        bone_shape_terms_.middleRows(3 * j, 3) =
            bone_shape_terms_.middleRows(3 * parent, 3) +
            up.rotation * (model_.joint_basis.middleRows(3 * j, 3) -
                           model_.joint_basis.middleRows(3 * parent, 3));
      }
    }
    bone.offset = bone.head - bone.rotation * t;
  }
  // Children needed their parents' d p / d s above; only now turn each row block into
  // d p_j / d s - M_j JB_j.
  if (ns > 0) {
    for (int j = 0; j < nb; ++j) {
      bone_shape_terms_.middleRows(3 * j, 3) -=
          bones_[j].rotation * model_.joint_basis.middleRows(3 * j, 3);
    }
  }
}

Eigen::Matrix<double, 3, 4> Skinner::BoneTransform(int bone) const {
  Eigen::Matrix<double, 3, 4> a;
  a.leftCols<3>() = bones_[bone].rotation;
  a.col(3) = bones_[bone].offset;
  return a;
}

void Skinner::PoseVertices(Eigen::VectorXd& out) const {
  const int nv = model_.num_vertices();
  if (out.size() != 3 * nv) out.resize(3 * nv);
  ParallelFor(static_cast<std::size_t>(nv), 4 * kPointsPerChunk, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const Eigen::Vector3d x = rest_vertices_.segment<3>(3 * i);
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int k = model_.weight_offset[i]; k < model_.weight_offset[i + 1]; ++k) {
        const PosedBone& bone = bones_[model_.weight_bone[k]];
        sum += model_.weight_value[k] * (bone.rotation * x + bone.offset);
      }
      out.segment<3>(3 * i) = sum;
    }
  });
}

void Skinner::PosePoint(const PointRef& point, double* position, double* d_pose_rows,
                        double* d_shape_rows) const {
  const Skeleton& skeleton = model_.skeleton;
  // Per touched posed bone k: sum of w_j A_j(x) and of w_j over influences j in subtree(k).
  std::array<int, kMaxTouchedBones> touched_bone;
  std::array<Eigen::Vector3d, kMaxTouchedBones> touched_sum;
  std::array<double, kMaxTouchedBones> touched_weight;
  int touched = 0;

  Eigen::Vector3d posed = Eigen::Vector3d::Zero();
  Eigen::Matrix3d blended_rotation = Eigen::Matrix3d::Zero();
  for (int n = 0; n < point.count; ++n) {
    const int j = point.bones[n];
    const double w = point.weights[n];
    const PosedBone& bone = bones_[j];
    const Eigen::Vector3d x = bone.rotation * point.rest + bone.offset;
    posed += w * x;
    if (d_shape_rows != nullptr) blended_rotation += w * bone.rotation;
    if (d_pose_rows == nullptr) continue;
    for (int k = j; k >= 0; k = skeleton.parent[k]) {
      if (bones_[k].first_column < 0) continue;
      int slot = 0;
      while (slot < touched && touched_bone[slot] != k) ++slot;
      if (slot == touched) {
        BODIES_CHECK(touched < kMaxTouchedBones, "skeleton deeper than kMaxTouchedBones");
        touched_bone[slot] = k;
        touched_sum[slot].setZero();
        touched_weight[slot] = 0;
        ++touched;
      }
      touched_sum[slot] += w * x;
      touched_weight[slot] += w;
    }
  }
  Eigen::Map<Eigen::Vector3d> position_out(position);
  position_out = posed;

  if (d_pose_rows != nullptr) {
    const int np = model_.pose_size();
    Eigen::Map<JacobianMatrix> rows(d_pose_rows, 3, np);
    rows.setZero();
    // Weights sum to 1 (CheckConsistent), so translation moves the point by the identity.
    rows.leftCols<3>().setIdentity();
    for (int slot = 0; slot < touched; ++slot) {
      const PosedBone& bone = bones_[touched_bone[slot]];
      const Eigen::Vector3d lever = touched_sum[slot] - touched_weight[slot] * bone.head;
      for (int q = 0; q < 3; ++q) rows.col(bone.first_column + q) = bone.axes.col(q).cross(lever);
    }
  }
  if (d_shape_rows != nullptr) {
    const int ns = model_.num_shapes();
    Eigen::Map<JacobianMatrix> rows(d_shape_rows, 3, ns);
    if (ns == 0) return;
    if (point.shape_block != nullptr) {
      rows.noalias() =
          blended_rotation * Eigen::Map<const JacobianMatrix>(point.shape_block, 3, ns);
    } else {
      rows.setZero();
    }
    for (int n = 0; n < point.count; ++n) {
      rows += point.weights[n] * bone_shape_terms_.middleRows(3 * point.bones[n], 3);
    }
  }
}

void Skinner::VertexJacobians(std::span<const int> vertices, Eigen::VectorXd& positions,
                              JacobianMatrix* d_pose, JacobianMatrix* d_shape) const {
  const int n = static_cast<int>(vertices.size());
  const int np = model_.pose_size();
  const int ns = model_.num_shapes();
  if (positions.size() != 3 * n) positions.resize(3 * n);
  if (d_pose != nullptr && (d_pose->rows() != 3 * n || d_pose->cols() != np))
    d_pose->resize(3 * n, np);
  if (d_shape != nullptr && (d_shape->rows() != 3 * n || d_shape->cols() != ns))
    d_shape->resize(3 * n, ns);
  ParallelFor(static_cast<std::size_t>(n), kPointsPerChunk, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const int v = vertices[i];
      BODIES_CHECK(v >= 0 && v < model_.num_vertices(), "vertex index out of range");
      const int first = model_.weight_offset[v];
      const PointRef point{
          rest_vertices_.segment<3>(3 * v),
          ns > 0 ? model_.vertex_basis.data() + 3 * static_cast<std::size_t>(v) * ns : nullptr,
          model_.weight_bone.data() + first, model_.weight_value.data() + first,
          model_.weight_offset[v + 1] - first};
      PosePoint(point, positions.data() + 3 * i, d_pose ? d_pose->data() + 3 * i * np : nullptr,
                d_shape ? d_shape->data() + 3 * i * ns : nullptr);
    }
  });
}

void Skinner::JointJacobians(std::span<const int> bones, Eigen::VectorXd& positions,
                             JacobianMatrix* d_pose, JacobianMatrix* d_shape) const {
  const int n = static_cast<int>(bones.size());
  const int np = model_.pose_size();
  const int ns = model_.num_shapes();
  if (positions.size() != 3 * n) positions.resize(3 * n);
  if (d_pose != nullptr && (d_pose->rows() != 3 * n || d_pose->cols() != np))
    d_pose->resize(3 * n, np);
  if (d_shape != nullptr && (d_shape->rows() != 3 * n || d_shape->cols() != ns))
    d_shape->resize(3 * n, ns);
  const double one = 1.0;
  for (int i = 0; i < n; ++i) {
    const int j = bones[i];
    BODIES_CHECK(j >= 0 && j < model_.num_bones(), "bone index out of range");
    // A bone head moves rigidly with its own bone (A_j(t_j) = p_j).
    const PointRef point{
        rest_joints_.segment<3>(3 * j),
        ns > 0 ? model_.joint_basis.data() + 3 * static_cast<std::size_t>(j) * ns : nullptr,
        &bones[i], &one, 1};
    PosePoint(point, positions.data() + 3 * i, d_pose ? d_pose->data() + 3 * i * np : nullptr,
              d_shape ? d_shape->data() + 3 * i * ns : nullptr);
  }
}

void Skinner::LandmarkJacobians(Eigen::VectorXd& positions, JacobianMatrix* d_pose,
                                JacobianMatrix* d_shape) const {
  const int n = static_cast<int>(model_.landmarks.size());
  const int np = model_.pose_size();
  const int ns = model_.num_shapes();
  if (positions.size() != 3 * n) positions.resize(3 * n);
  if (d_pose != nullptr && (d_pose->rows() != 3 * n || d_pose->cols() != np))
    d_pose->resize(3 * n, np);
  if (d_shape != nullptr && (d_shape->rows() != 3 * n || d_shape->cols() != ns))
    d_shape->resize(3 * n, ns);
  const double one = 1.0;
  for (int i = 0; i < n; ++i) {
    const Landmark& l = model_.landmarks[i];
    Eigen::Vector3d rest = l.mean;
    if (ns > 0) rest += l.basis * shape_;
    const PointRef point{rest, ns > 0 ? l.basis.data() : nullptr, &l.bone, &one, 1};
    PosePoint(point, positions.data() + 3 * i, d_pose ? d_pose->data() + 3 * i * np : nullptr,
              d_shape ? d_shape->data() + 3 * i * ns : nullptr);
  }
}

}  // namespace bodies
