#include "energy/feature_term.h"

#include <cmath>

#include "core/error.h"

namespace bodies {

void FeatureTermOptions::Check() const {
  if (!(std::isfinite(weight) && weight >= 0)) {
    ThrowInputError("FeatureTermOptions", "weight must be finite and >= 0");
  }
}

double FeatureWeightSchedule::WeightAt(int outer_iteration) const {
  BODIES_CHECK(outer_iteration >= 0, "negative outer iteration");
  if (outer_iteration >= zero_from) return 0.0;
  return initial_weight * std::pow(decay, outer_iteration);
}

void FeatureWeightSchedule::Check() const {
  if (!(std::isfinite(initial_weight) && initial_weight >= 0 && decay >= 0 && decay <= 1 &&
        zero_from >= 0)) {
    ThrowInputError("FeatureWeightSchedule",
                    "need initial_weight >= 0, decay in [0, 1] and zero_from >= 0");
  }
}

FeatureTerm::FeatureTerm(const FeatureTermOptions& options) : options_(options) {
  options_.Check();
}

void FeatureTerm::set_weight(double weight) {
  options_.weight = weight;
  options_.Check();
}

void FeatureTerm::SetObservations(const BodyModel& model, const FeatureObservations& observations,
                                  const Eigen::Isometry3d& camera_from_model) {
  const std::size_t n = model.landmarks.size();
  BODIES_CHECK(observations.positions_in_camera.size() == n && observations.confidence.size() == n,
               "feature observations must match the model's landmarks");
  const Eigen::Isometry3d model_from_camera = camera_from_model.inverse();
  targets_in_model_.assign(n, Eigen::Vector3d::Zero());
  sqrt_confidence_.assign(n, 0.0);
  num_present_ = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const auto& position = observations.positions_in_camera[j];
    const double c = observations.confidence[j];
    if (!position || !position->allFinite() || !std::isfinite(c) || c <= 0) continue;
    targets_in_model_[j] = model_from_camera * *position;
    sqrt_confidence_[j] = std::sqrt(std::min(c, 1.0));
    ++num_present_;
  }
}

double FeatureTerm::Cost(const Skinner& skinner) {
  skinner.LandmarkJacobians(positions_, nullptr, nullptr);
  double cost = 0;
  for (std::size_t j = 0; j < targets_in_model_.size(); ++j) {
    if (sqrt_confidence_[j] == 0) continue;
    cost += sqrt_confidence_[j] * sqrt_confidence_[j] *
            (positions_.segment<3>(3 * j) - targets_in_model_[j]).squaredNorm();
  }
  return options_.weight * cost;
}

void FeatureTerm::Linearize(const Skinner& skinner, NormalEquations& equations) {
  skinner.LandmarkJacobians(positions_, &d_pose_, nullptr);
  const int n = static_cast<int>(targets_in_model_.size());
  if (residuals_.size() != 3 * n) residuals_.resize(3 * n);
  for (int j = 0; j < n; ++j) {
    const double s = sqrt_confidence_[j];
    residuals_.segment<3>(3 * j) = s * (positions_.segment<3>(3 * j) - targets_in_model_[j]);
    d_pose_.middleRows(3 * j, 3) *= s;
  }
  equations.AddResiduals(residuals_, d_pose_, options_.weight);
}

}  // namespace bodies
