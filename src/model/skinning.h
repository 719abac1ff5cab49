#pragma once

// Linear blend skinning with the paper's parametrisation (§2.1) and its analytic Jacobians.
//
// Pose vector layout (size model.pose_size()):
//   [0..2]   root translation (metres, model frame)
//   [3..5]   root rotation, Euler YXZ (yaw, pitch, roll) about the root bone's head, model axes
//   [6+3m..] Euler XYZ angles of bone model.tracked_bones[m], about its rest frame's axes
// Bone j is posed by the rigid map A_j(x) = M_j (x - t_j) + p_j, where t_j is its rest head,
//   M_root = E_yxz(root),   M_j = M_parent * R_rest_j * E_xyz(beta_j) * R_rest_j^T,
//   p_root = t_root + translation,   p_j = p_parent + M_parent (t_j - t_parent),
// which is T_pose * T_rest^-1 of §2.1 written in the model frame. A vertex is
// x' = sum_j w_j A_j(x_rest). The zero pose is the identity, so it reproduces the rest mesh.
//
// Derivatives: angle q of bone k turns the subtree of k about the posed head p_k around the
// world axis a_q (EulerAxes), so d x'/d q = a_q x (sum_{j in subtree(k)} w_j A_j(x) - W_k p_k)
// with W_k the weights in that subtree; translation moves every point by the identity. For shape,
// d x'/d s = sum_j w_j (M_j (B_x - JB_j) + dp_j/ds), with B_x the point's 3 x S basis block.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "model/body_model.h"

namespace bodies {

// Row-major Jacobians: rows 3i, 3i+1, 3i+2 are d(x, y, z) of the i-th requested point.
using JacobianMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class Skinner {
 public:
  // Keeps a reference: the model must outlive the skinner. Starts at the mean shape, zero pose.
  explicit Skinner(const BodyModel& model);

  // shape: S weights (or empty for the mean shape). Recomputes rest vertices and joints and,
  // because bone heads move with shape, the posed skeleton.
  void SetShape(const Eigen::VectorXd& shape);
  // pose: model.pose_size() values (layout above).
  void SetPose(const Eigen::VectorXd& pose);

  const BodyModel& model() const { return model_; }
  const Eigen::VectorXd& shape() const { return shape_; }
  const Eigen::VectorXd& pose() const { return pose_; }
  const Eigen::VectorXd& rest_vertices() const { return rest_vertices_; }  // 3V
  const Eigen::VectorXd& rest_joints() const { return rest_joints_; }      // 3J

  // Posed skeleton: M_j and p_j above, and the full rigid map A_j as a 3x4 [M_j | p_j - M_j t_j].
  const Eigen::Matrix3d& bone_rotation(int bone) const { return bones_[bone].rotation; }
  const Eigen::Vector3d& joint_position(int bone) const { return bones_[bone].head; }
  Eigen::Matrix<double, 3, 4> BoneTransform(int bone) const;

  // All posed vertices, 3V (resized only when its size differs).
  void PoseVertices(Eigen::VectorXd& out) const;

  // Posed positions of the given vertices (3n) and, when non-null, Jacobians w.r.t. pose
  // (3n x P) and shape (3n x S). Outputs are resized only when their size differs.
  void VertexJacobians(std::span<const int> vertices, Eigen::VectorXd& positions,
                       JacobianMatrix* d_pose, JacobianMatrix* d_shape) const;

  // Same for bone heads (posed joint positions p_j) of the given bones.
  void JointJacobians(std::span<const int> bones, Eigen::VectorXd& positions,
                      JacobianMatrix* d_pose, JacobianMatrix* d_shape) const;

  // Same for model.landmarks (the 15 tracker joints), all of them, in order.
  void LandmarkJacobians(Eigen::VectorXd& positions, JacobianMatrix* d_pose,
                         JacobianMatrix* d_shape) const;

 private:
  struct PosedBone {
    Eigen::Matrix3d rotation;  // M_j
    Eigen::Vector3d head;      // p_j
    Eigen::Vector3d offset;    // p_j - M_j t_j
    Eigen::Matrix3d axes;      // world axes of this bone's 3 angles (if it has any)
    int first_column = -1;     // column of its first angle in the pose vector, or -1
  };
  // One point to pose: rest position, its 3 x S shape block (row-major, may be null when S = 0),
  // and its influences.
  struct PointRef {
    Eigen::Vector3d rest;
    const double* shape_block;
    const int* bones;
    const double* weights;
    int count;
  };
  void PosePoint(const PointRef& point, double* position, double* d_pose_rows,
                 double* d_shape_rows) const;
  void UpdateSkeleton();

  const BodyModel& model_;
  Eigen::VectorXd shape_;
  Eigen::VectorXd pose_;
  Eigen::VectorXd rest_vertices_;
  Eigen::VectorXd rest_joints_;
  std::vector<PosedBone> bones_;
  // d p_j / d s - M_j JB_j for every bone j, 3 x S row-major each, stacked (3J x S).
  JacobianMatrix bone_shape_terms_;
  std::vector<int> column_of_bone_;  // first pose column of each bone, -1 if untracked
};

}  // namespace bodies
