#include "energy/pose_problem.h"

namespace bodies {

void PoseProblemOptions::Check() const {
  features.Check();
  surface.Check();
  contour.Check();
  prior.Check();
  smoothness.Check();
  solver.Check();
}

PoseProblem::PoseProblem(Skinner& skinner, const PoseProblemOptions& options,
                         const PosePrior* prior)
    : skinner_(skinner),
      features_(options.features),
      surface_(options.surface),
      contour_(options.contour),
      prior_(skinner.model(), prior, options.prior),
      smoothness_(options.smoothness),
      terms_{&features_, &surface_, &contour_, &prior_, &smoothness_},
      solver_(options.solver) {}

int PoseProblem::NumParameters() const { return skinner_.model().pose_size(); }

void PoseProblem::Linearize(const Eigen::VectorXd& pose, NormalEquations& equations) {
  skinner_.SetPose(pose);
  for (PoseTerm* term : terms_) {
    if (term->active()) term->Linearize(skinner_, equations);
  }
}

double PoseProblem::Cost(const Eigen::VectorXd& pose) {
  skinner_.SetPose(pose);
  double cost = 0;
  for (PoseTerm* term : terms_) {
    if (term->active()) cost += term->Cost(skinner_);
  }
  return cost;
}

LevenbergMarquardtSummary PoseProblem::Solve(Eigen::VectorXd& pose) {
  const LevenbergMarquardtSummary summary = solver_.Solve(*this, pose);
  // The last evaluation may have been a rejected trial step.
  skinner_.SetPose(pose);
  return summary;
}

std::vector<std::pair<std::string_view, double>> PoseProblem::TermCosts(
    const Eigen::VectorXd& pose) {
  skinner_.SetPose(pose);
  std::vector<std::pair<std::string_view, double>> costs;
  for (PoseTerm* term : terms_)
    costs.emplace_back(term->name(), term->active() ? term->Cost(skinner_) : 0.0);
  return costs;
}

}  // namespace bodies
