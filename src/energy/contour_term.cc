#include "energy/contour_term.h"

#include <cmath>

#include "core/error.h"

namespace bodies {

void ContourTermOptions::Check() const {
  if (!(std::isfinite(weight) && weight >= 0 && std::isfinite(min_depth_m) && min_depth_m > 0)) {
    ThrowInputError("ContourTermOptions", "need weight >= 0 and min_depth_m > 0");
  }
}

ContourTerm::ContourTerm(const ContourTermOptions& options) : options_(options) {
  options_.Check();
}

void ContourTerm::SetCorrespondences(std::span<const ContourCorrespondence> correspondences,
                                     const BodyModel& model, const PinholeCamera& camera,
                                     const Eigen::Isometry3d& camera_from_model) {
  camera_ = camera;
  camera_from_model_ = camera_from_model;
  vertices_.clear();
  pixels_.clear();
  scaled_normals_.clear();
  num_dropped_ = 0;
  for (const ContourCorrespondence& c : correspondences) {
    BODIES_CHECK(c.vertex >= 0 && c.vertex < model.num_vertices(), "vertex index out of range");
    if (!c.pixel.allFinite() || !c.normal.allFinite() || !std::isfinite(c.weight) ||
        c.weight <= 0) {
      ++num_dropped_;
      continue;
    }
    vertices_.push_back(c.vertex);
    pixels_.push_back(c.pixel);
    scaled_normals_.push_back(std::sqrt(c.weight) * c.normal);
  }
}

double ContourTerm::Residual(int i, const Eigen::Vector3d& vertex_in_model,
                             Eigen::RowVector3d* d_vertex) const {
  const Eigen::Vector3d p = camera_from_model_ * vertex_in_model;
  if (p.z() < options_.min_depth_m) {
    if (d_vertex != nullptr) d_vertex->setZero();
    return 0.0;
  }
  const Eigen::Vector2d& n = scaled_normals_[i];
  const double r = n.dot(camera_.Project(p) - pixels_[i]);
  if (d_vertex != nullptr) {
    // n^T dpi/dp, then through the rigid camera_from_model.
    const double inv_z = 1.0 / p.z();
    const double a = n.x() * camera_.fx * inv_z;
    const double b = n.y() * camera_.fy * inv_z;
    const Eigen::RowVector3d d_camera(a, b, -(a * p.x() + b * p.y()) * inv_z);
    *d_vertex = d_camera * camera_from_model_.linear();
  }
  return r;
}

double ContourTerm::Cost(const Skinner& skinner) {
  skinner.VertexJacobians(vertices_, positions_, nullptr, nullptr);
  double cost = 0;
  for (int i = 0; i < size(); ++i) {
    const double r = Residual(i, positions_.segment<3>(3 * i), nullptr);
    cost += r * r;
  }
  return options_.weight * cost;
}

void ContourTerm::Linearize(const Skinner& skinner, NormalEquations& equations) {
  skinner.VertexJacobians(vertices_, positions_, &d_pose_, nullptr);
  const int n = size();
  const int p = static_cast<int>(d_pose_.cols());
  if (residuals_.size() != n) residuals_.resize(n);
  if (jacobian_.rows() != n || jacobian_.cols() != p) jacobian_.resize(n, p);
  Eigen::RowVector3d d_vertex;
  for (int i = 0; i < n; ++i) {
    residuals_[i] = Residual(i, positions_.segment<3>(3 * i), &d_vertex);
    jacobian_.row(i).noalias() = d_vertex * d_pose_.middleRows<3>(3 * i);
  }
  equations.AddResiduals(residuals_, jacobian_, options_.weight);
}

}  // namespace bodies
