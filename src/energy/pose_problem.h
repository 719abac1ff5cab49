#pragma once

// The per-frame tracking energy (§2.7, "tracking"): with the shape fixed, the pose minimises
//   E = w1 E_features + w2 E_surface + w3 E_contour + E_prior + w4 E_smoothness
// (Eq. 1, 2, §2.4, Eq. 4-7, Eq. 8) by Levenberg-Marquardt with analytic normal equations. Every
// evaluation poses the Skinner once and lets each active term read it.
//
// Usage per outer iteration: set the terms' data (features, correspondences, previous pose),
// adjust weights (e.g. FeatureWeightSchedule), then Solve(pose).

#include <string_view>
#include <utility>
#include <vector>

#include "energy/contour_term.h"
#include "energy/feature_term.h"
#include "energy/pose_prior.h"
#include "energy/smoothness_term.h"
#include "energy/surface_term.h"
#include "solve/levenberg_marquardt.h"

namespace bodies {

struct PoseProblemOptions {
  FeatureTermOptions features;
  SurfaceTermOptions surface;
  ContourTermOptions contour;
  PosePriorTermOptions prior;
  SmoothnessTermOptions smoothness;
  LevenbergMarquardtOptions solver;
  void Check() const;
};

class PoseProblem final : public LeastSquaresProblem {
 public:
  // skinner: posed by every evaluation; its shape is held fixed. prior: trained PCA prior, or
  // null for the neutral prior of Eq. (7); not owned. Both must outlive the problem.
  PoseProblem(Skinner& skinner, const PoseProblemOptions& options = {},
              const PosePrior* prior = nullptr);

  FeatureTerm& features() { return features_; }
  SurfaceTerm& surface() { return surface_; }
  ContourTerm& contour() { return contour_; }
  PosePriorTerm& prior() { return prior_; }
  SmoothnessTerm& smoothness() { return smoothness_; }

  // E.g. more iterations for the initial IK on the features alone (the paper's averaged 24.1).
  void set_solver_options(const LevenbergMarquardtOptions& options) {
    solver_ = LevenbergMarquardt(options);
  }

  // Minimises E from `pose` (in/out). On return the skinner is posed at the returned pose.
  LevenbergMarquardtSummary Solve(Eigen::VectorXd& pose);

  // Each term's weighted cost at `pose` (inactive terms report 0), for result.json's energies.
  std::vector<std::pair<std::string_view, double>> TermCosts(const Eigen::VectorXd& pose);

  // LeastSquaresProblem.
  int NumParameters() const override;
  void Linearize(const Eigen::VectorXd& pose, NormalEquations& equations) override;
  double Cost(const Eigen::VectorXd& pose) override;

 private:
  Skinner& skinner_;
  FeatureTerm features_;
  SurfaceTerm surface_;
  ContourTerm contour_;
  PosePriorTerm prior_;
  SmoothnessTerm smoothness_;
  std::vector<PoseTerm*> terms_;
  LevenbergMarquardt solver_;
};

}  // namespace bodies
