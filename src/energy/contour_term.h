#pragma once

// Contour constraints (§2.4): for correspondences between posed template vertices on the mesh
// silhouette and depth-contour pixels with 2D unit normals n_i (Eq. 3, the blurred contour image
// gradient), the point-to-line distance in the image plane:
//   E_contour = sum_i w_i (n_i^T (pi(camera_from_model v_i) - u_i))^2,
// with pi the pinhole projection (PinholeCamera::Project) and u_i the contour pixel.
//
// Why the 2D residual (pixels) rather than the 3D variant with normal (nx, ny, 0): Eq. (3)'s
// normal is a direction in the image, and a contour pixel's own depth is the least reliable
// measurement of the frame (mixed foreground/background pixels, edges that bleed 1-2 px into the
// background), so a 3D target point would inherit a wrong depth. The 2D distance uses only where
// the boundary is, and the paper's rejection test is also done in 2D.
//
// Residual layout: one per correspondence, in input order: sqrt(w_i) n_i^T (pi(v_i) - u_i), in
// pixels; Jacobian row sqrt(w_i) n_i^T dpi/dp R dv_i/dpose over the whole pose vector, with
// dpi/dp = [fx/z, 0, -fx x/z^2; 0, fy/z, -fy y/z^2] and R the rotation of camera_from_model.
// A vertex closer to the camera than min_depth_m (behind it, or at the projection's pole) gives a
// zero residual and a zero row: a vertex the camera cannot see has no contour to match.

#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "core/camera.h"
#include "energy/pose_term.h"

namespace bodies {

struct ContourTermOptions {
  // w of E_contour, per squared pixel. One pixel at a typical 2.5 m is 2.5 / 570 m = 4.4 mm
  // laterally, so w = (2.5 / 570)^2 = 1.9e-5 makes a pixel of contour error cost what 4.4 mm of
  // point-to-plane error costs (weight 1).
  double weight = 1.9e-5;
  // Nearest depth (metres) at which a vertex is projected.
  double min_depth_m = 0.05;
  void Check() const;
};

struct ContourCorrespondence {
  int vertex = 0;          // template silhouette vertex
  Eigen::Vector2d pixel;   // depth-contour pixel (u right, v down)
  Eigen::Vector2d normal;  // 2D unit normal of the depth contour at that pixel, Eq. (3)
  double weight = 1.0;     // per-correspondence w_i >= 0
};

class ContourTerm final : public PoseTerm {
 public:
  explicit ContourTerm(const ContourTermOptions& options = {});

  // Vertex indices must be valid (BODIES_CHECK); non-finite or non-positive-weight
  // correspondences are dropped (num_dropped()).
  void SetCorrespondences(std::span<const ContourCorrespondence> correspondences,
                          const BodyModel& model, const PinholeCamera& camera,
                          const Eigen::Isometry3d& camera_from_model);
  int size() const { return static_cast<int>(vertices_.size()); }
  int num_dropped() const { return num_dropped_; }

  std::string_view name() const override { return "contour"; }
  bool active() const override { return options_.weight > 0 && !vertices_.empty(); }
  double Cost(const Skinner& skinner) override;
  void Linearize(const Skinner& skinner, NormalEquations& equations) override;

 private:
  // Residual of correspondence i at posed vertex v (model frame); fills the 1 x 3 derivative
  // d r / d v when d_vertex is non-null.
  double Residual(int i, const Eigen::Vector3d& vertex_in_model,
                  Eigen::RowVector3d* d_vertex) const;

  ContourTermOptions options_;
  PinholeCamera camera_;
  Eigen::Isometry3d camera_from_model_ = Eigen::Isometry3d::Identity();
  std::vector<int> vertices_;
  std::vector<Eigen::Vector2d> pixels_;
  std::vector<Eigen::Vector2d> scaled_normals_;  // sqrt(w_i) n_i
  int num_dropped_ = 0;
  Eigen::VectorXd positions_;
  JacobianMatrix d_pose_;
  Eigen::VectorXd residuals_;
  RowMajorMatrixXd jacobian_;
};

}  // namespace bodies
