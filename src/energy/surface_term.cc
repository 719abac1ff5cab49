#include "energy/surface_term.h"

#include <cmath>

#include "core/error.h"

namespace bodies {

void SurfaceTermOptions::Check() const {
  if (!(std::isfinite(weight) && weight >= 0)) {
    ThrowInputError("SurfaceTermOptions", "weight must be finite and >= 0");
  }
}

SurfaceTerm::SurfaceTerm(const SurfaceTermOptions& options) : options_(options) {
  options_.Check();
}

void SurfaceTerm::SetCorrespondences(std::span<const SurfaceCorrespondence> correspondences,
                                     const BodyModel& model,
                                     const Eigen::Isometry3d& camera_from_model) {
  const Eigen::Isometry3d model_from_camera = camera_from_model.inverse();
  vertices_.clear();
  points_in_model_.clear();
  scaled_normals_in_model_.clear();
  num_dropped_ = 0;
  for (const SurfaceCorrespondence& c : correspondences) {
    BODIES_CHECK(c.vertex >= 0 && c.vertex < model.num_vertices(), "vertex index out of range");
    if (!c.point_in_camera.allFinite() || !c.normal_in_camera.allFinite() ||
        !std::isfinite(c.weight) || c.weight <= 0) {
      ++num_dropped_;
      continue;
    }
    vertices_.push_back(c.vertex);
    points_in_model_.push_back(model_from_camera * c.point_in_camera);
    scaled_normals_in_model_.push_back(std::sqrt(c.weight) *
                                       (model_from_camera.linear() * c.normal_in_camera));
  }
}

double SurfaceTerm::Cost(const Skinner& skinner) {
  skinner.VertexJacobians(vertices_, positions_, nullptr, nullptr);
  double cost = 0;
  for (std::size_t i = 0; i < vertices_.size(); ++i) {
    const double r =
        scaled_normals_in_model_[i].dot(positions_.segment<3>(3 * i) - points_in_model_[i]);
    cost += r * r;
  }
  return options_.weight * cost;
}

void SurfaceTerm::Linearize(const Skinner& skinner, NormalEquations& equations) {
  skinner.VertexJacobians(vertices_, positions_, &d_pose_, nullptr);
  const int n = size();
  const int p = static_cast<int>(d_pose_.cols());
  if (residuals_.size() != n) residuals_.resize(n);
  if (jacobian_.rows() != n || jacobian_.cols() != p) jacobian_.resize(n, p);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& normal = scaled_normals_in_model_[i];
    residuals_[i] = normal.dot(positions_.segment<3>(3 * i) - points_in_model_[i]);
    jacobian_.row(i).noalias() = normal.transpose() * d_pose_.middleRows<3>(3 * i);
  }
  if (options_.sparse_accumulation) {
    equations.AddSparseResiduals(residuals_, jacobian_, options_.weight);
  } else {
    equations.AddResiduals(residuals_, jacobian_, options_.weight);
  }
}

}  // namespace bodies
