#pragma once

// Point-to-plane constraints, Eq. (2): E_surface = sum_i w_i (n_i^T (v_i - x_i))^2 for given
// correspondences between posed template vertices v_i and scan points x_i with unit normals n_i
// (projective association, §2.3, is the caller's job; the term takes its result).
//
// Residual layout: one per kept correspondence, in input order: sqrt(w_i) n_i^T (v_i - x_i),
// metres; the Jacobian row is sqrt(w_i) n_i^T dv_i/dpose over the whole pose vector. All vertices
// are posed in one Skinner::VertexJacobians call; buffers are reused between calls.

#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "energy/pose_term.h"

namespace bodies {

struct SurfaceTermOptions {
  // w of E_surface: the reference term (1 m^2 per residual); the others are scaled against it.
  double weight = 1.0;
  // Accumulate with NormalEquations::AddSparseResiduals (skips the zero columns of each vertex's
  // row) rather than the dense rank update: 1.6x faster for a whole linearization of 3,000
  // correspondences on a 60-value pose (bench/solve_bench, BM_LinearizeSurfaceAndFeatures).
  bool sparse_accumulation = true;
  void Check() const;
};

struct SurfaceCorrespondence {
  int vertex = 0;                    // template vertex index
  Eigen::Vector3d point_in_camera;   // scan point x_i, metres
  Eigen::Vector3d normal_in_camera;  // scan normal n_i, unit length
  double weight = 1.0;               // per-correspondence w_i >= 0 (robust weights, confidence)
};

class SurfaceTerm final : public PoseTerm {
 public:
  explicit SurfaceTerm(const SurfaceTermOptions& options = {});

  // Vertex indices must be valid for the model (BODIES_CHECK). Correspondences with a non-finite
  // point, normal or weight, or a weight <= 0, are dropped (num_dropped()). camera_from_model as
  // in FeatureTerm::SetObservations.
  void SetCorrespondences(std::span<const SurfaceCorrespondence> correspondences,
                          const BodyModel& model, const Eigen::Isometry3d& camera_from_model);
  int size() const { return static_cast<int>(vertices_.size()); }
  int num_dropped() const { return num_dropped_; }
  double weight() const { return options_.weight; }

  std::string_view name() const override { return "surface"; }
  bool active() const override { return options_.weight > 0 && !vertices_.empty(); }
  double Cost(const Skinner& skinner) override;
  void Linearize(const Skinner& skinner, NormalEquations& equations) override;

 private:
  SurfaceTermOptions options_;
  // Structure of arrays for the residual loop; targets and normals moved into the model frame
  // once (the point-to-plane distance is invariant under the rigid camera_from_model), normals
  // pre-scaled by sqrt(w_i).
  std::vector<int> vertices_;
  std::vector<Eigen::Vector3d> points_in_model_;
  std::vector<Eigen::Vector3d> scaled_normals_in_model_;
  int num_dropped_ = 0;
  Eigen::VectorXd positions_;
  JacobianMatrix d_pose_;
  Eigen::VectorXd residuals_;
  RowMajorMatrixXd jacobian_;
};

}  // namespace bodies
