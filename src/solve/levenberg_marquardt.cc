#include "solve/levenberg_marquardt.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"

namespace bodies {
namespace {

constexpr const char* kOptionsName = "LevenbergMarquardtOptions";
// Nielsen's rule: the largest decrease of lambda on a very good step, and the initial growth
// factor nu after an accepted step.
constexpr double kMinDampingShrink = 1.0 / 3.0;
constexpr double kInitialGrowth = 2.0;

void Require(bool condition, const char* problem) {
  if (!condition) ThrowInputError(kOptionsName, problem);
}

}  // namespace

void LevenbergMarquardtOptions::Check() const {
  Require(max_iterations >= 1, "max_iterations must be >= 1");
  Require(std::isfinite(initial_damping) && initial_damping > 0, "initial_damping must be > 0");
  Require(min_damping > 0 && min_damping <= initial_damping && initial_damping <= max_damping &&
              std::isfinite(max_damping),
          "need 0 < min_damping <= initial_damping <= max_damping < inf");
  Require(min_diagonal > 0 && min_diagonal <= max_diagonal && std::isfinite(max_diagonal),
          "need 0 < min_diagonal <= max_diagonal < inf");
  Require(min_gain_ratio >= 0 && min_gain_ratio < 1, "min_gain_ratio must be in [0, 1)");
  Require(gradient_tolerance >= 0 && step_tolerance >= 0 && cost_change_tolerance >= 0,
          "tolerances must be >= 0");
}

const char* ToString(SolverTermination termination) {
  switch (termination) {
    case SolverTermination::kGradientTolerance:
      return "converged (gradient)";
    case SolverTermination::kStepTolerance:
      return "converged (step)";
    case SolverTermination::kCostChangeTolerance:
      return "converged (cost change)";
    case SolverTermination::kMaxIterations:
      return "max iterations";
    case SolverTermination::kNonFiniteLinearization:
      return "non-finite linearization";
    case SolverTermination::kNonFiniteStep:
      return "non-finite step";
    case SolverTermination::kLinearSolverFailure:
      return "linear solver failure";
  }
  return "unknown";
}

bool LevenbergMarquardtSummary::IsConverged() const {
  return termination == SolverTermination::kGradientTolerance ||
         termination == SolverTermination::kStepTolerance ||
         termination == SolverTermination::kCostChangeTolerance;
}

bool LevenbergMarquardtSummary::IsSolutionUsable() const {
  return (IsConverged() || termination == SolverTermination::kMaxIterations) &&
         std::isfinite(final_cost);
}

std::string LevenbergMarquardtSummary::BriefReport() const {
  char line[256];
  std::snprintf(line, sizeof line, "LM: %s after %d iterations (%d accepted), cost %.3e -> %.3e",
                ToString(termination), iterations, accepted, initial_cost, final_cost);
  return line;
}

LevenbergMarquardt::LevenbergMarquardt(const LevenbergMarquardtOptions& options)
    : options_(options) {
  options_.Check();
}

LevenbergMarquardtSummary LevenbergMarquardt::Solve(LeastSquaresProblem& problem,
                                                    Eigen::VectorXd& x) {
  const int p = problem.NumParameters();
  BODIES_CHECK(x.size() == p, "parameter vector size");
  LevenbergMarquardtSummary summary;
  double damping = options_.initial_damping;
  double growth = kInitialGrowth;

  equations_.Reset(p);
  problem.Linearize(x, equations_);
  summary.initial_cost = summary.final_cost = equations_.cost;
  summary.final_damping = damping;
  if (!equations_.AllFinite()) {
    summary.termination = SolverTermination::kNonFiniteLinearization;
    return summary;
  }
  double cost = equations_.cost;
  const double initial_gradient = equations_.Jtr.lpNorm<Eigen::Infinity>();

  summary.termination = SolverTermination::kMaxIterations;
  while (summary.iterations < options_.max_iterations) {
    if (equations_.Jtr.lpNorm<Eigen::Infinity>() <=
        options_.gradient_tolerance * initial_gradient) {
      summary.termination = SolverTermination::kGradientTolerance;
      break;
    }
    // (JtJ + lambda D) h = -Jtr, D = clamped diag(JtJ) (Marquardt's scaling).
    damped_ = equations_.JtJ;
    for (int i = 0; i < p; ++i) {
      const double d =
          std::clamp(equations_.JtJ(i, i), options_.min_diagonal, options_.max_diagonal);
      damped_(i, i) += damping * d;
    }
    cholesky_.compute(damped_);
    ++summary.iterations;
    if (cholesky_.info() != Eigen::Success) {
      summary.termination = SolverTermination::kLinearSolverFailure;
      break;
    }
    step_ = cholesky_.solve(equations_.Jtr);
    step_ *= -1;
    // Checked before any use, so garbage from the solve is reported rather than applied.
    if (!step_.allFinite()) {
      summary.termination = SolverTermination::kNonFiniteStep;
      break;
    }
    if (step_.norm() <= options_.step_tolerance * (x.norm() + options_.step_tolerance)) {
      summary.termination = SolverTermination::kStepTolerance;
      break;
    }
    trial_ = x + step_;
    const double trial_cost = problem.Cost(trial_);
    // E(x) - L(h): the decrease the Gauss-Newton model predicts.
    jtj_step_.noalias() = equations_.JtJ * step_;
    const double predicted = -(2 * step_.dot(equations_.Jtr) + step_.dot(jtj_step_));
    const double rho = (cost - trial_cost) / predicted;
    if (std::isfinite(trial_cost) && predicted > 0 && rho > options_.min_gain_ratio) {
      x.swap(trial_);
      ++summary.accepted;
      const double shrink = std::max(kMinDampingShrink, 1 - std::pow(2 * rho - 1, 3));
      damping = std::max(options_.min_damping, damping * shrink);
      growth = kInitialGrowth;
      const double previous_cost = cost;
      equations_.Reset(p);
      problem.Linearize(x, equations_);
      if (!equations_.AllFinite()) {
        // x is the accepted point, whose Cost() was finite; the bad linearization moves nothing.
        cost = trial_cost;
        summary.termination = SolverTermination::kNonFiniteLinearization;
        break;
      }
      cost = equations_.cost;
      if (previous_cost - cost <= options_.cost_change_tolerance * previous_cost) {
        summary.termination = SolverTermination::kCostChangeTolerance;
        break;
      }
    } else {
      damping = std::min(options_.max_damping, damping * growth);
      growth *= 2;
    }
  }
  summary.final_cost = cost;
  summary.final_damping = damping;
  return summary;
}

}  // namespace bodies
