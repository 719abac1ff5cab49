#include "energy/smoothness_term.h"

#include <cmath>

#include "core/error.h"

namespace bodies {
namespace {
constexpr int kRootSize = 6;  // root translation and rotation lead the pose vector
}  // namespace

void SmoothnessTermOptions::Check() const {
  if (!(std::isfinite(weight) && weight >= 0)) {
    ThrowInputError("SmoothnessTermOptions", "weight must be finite and >= 0");
  }
}

SmoothnessTerm::SmoothnessTerm(const SmoothnessTermOptions& options) : options_(options) {
  options_.Check();
}

void SmoothnessTerm::SetPreviousPose(const Eigen::VectorXd& previous_pose) {
  BODIES_CHECK(previous_pose.size() > kRootSize && previous_pose.allFinite(), "previous pose");
  previous_ = previous_pose;
  has_previous_ = true;
}

void SmoothnessTerm::SetColumnScale(const Eigen::VectorXd& scale) {
  BODIES_CHECK(scale.size() > kRootSize && scale.allFinite() && (scale.array() >= 0).all(),
               "column scale");
  scale_ = scale;
  has_scale_ = true;
}

int SmoothnessTerm::FirstColumn() const { return options_.include_root ? 0 : kRootSize; }

double SmoothnessTerm::Cost(const Skinner& skinner) {
  BODIES_CHECK(skinner.pose().size() == previous_.size(), "previous pose size");
  const int first = FirstColumn();
  const Eigen::Index n = previous_.size() - first;
  const auto change = (skinner.pose().tail(n) - previous_.tail(n)).array();
  if (!has_scale_) return options_.weight * change.square().sum();
  BODIES_CHECK(scale_.size() == previous_.size(), "column scale size");
  return options_.weight * (scale_.tail(n).array() * change.square()).sum();
}

void SmoothnessTerm::Linearize(const Skinner& skinner, NormalEquations& equations) {
  BODIES_CHECK(skinner.pose().size() == previous_.size() && equations.size() == previous_.size(),
               "previous pose size");
  const int first = FirstColumn();
  BODIES_CHECK(!has_scale_ || scale_.size() == previous_.size(), "column scale size");
  for (Eigen::Index c = first; c < previous_.size(); ++c) {
    const double w = has_scale_ ? options_.weight * scale_[c] : options_.weight;
    const double r = skinner.pose()[c] - previous_[c];
    equations.JtJ(c, c) += w;
    equations.Jtr[c] += w * r;
    equations.cost += w * r * r;
  }
}

}  // namespace bodies
