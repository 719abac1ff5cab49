#pragma once

// Levenberg-Marquardt for small dense problems with analytic normal equations: the pose solver of
// the tracker (paper §2.7: "the adaptive damping ... is needed as the problem is unstable because
// of the chain of variables that influences all the nodes below in the tree").
//
// Each iteration solves (JtJ + lambda D) h = -Jtr with Marquardt's scaling D = diag(JtJ), every
// entry clamped to [min_diagonal, max_diagonal] so that parameters without data are still damped
// (as Ceres' min_lm_diagonal / max_lm_diagonal). A trial step is accepted when the gain ratio
//   rho = (E(x) - E(x + h)) / (E(x) - L(h)),   L(h) = E + 2 h^T Jtr + h^T JtJ h
// exceeds min_gain_ratio; lambda follows Nielsen's rule (H. B. Nielsen, "Damping parameter in
// Marquardt's method", IMM-REP-1999-05, DTU; Madsen, Nielsen & Tingleff, "Methods for non-linear
// least squares problems", 2004, eq. 3.13, Algorithm 3.16):
//   accept: lambda *= max(1/3, 1 - (2 rho - 1)^3), nu = 2;   reject: lambda *= nu, nu *= 2.
// Trial steps are judged with the problem's cheap Cost() (small_gicp's error()); Linearize() runs
// only at accepted points.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>

#include "solve/normal_equations.h"

namespace bodies {

// A least-squares problem E(x) = sum of weighted squared residuals.
class LeastSquaresProblem {
 public:
  virtual ~LeastSquaresProblem() = default;
  virtual int NumParameters() const = 0;
  // Adds JtJ, Jtr and cost = E(x) at x into `equations`, which arrives Reset to NumParameters().
  virtual void Linearize(const Eigen::VectorXd& x, NormalEquations& equations) = 0;
  // E(x) alone, consistent with Linearize's cost.
  virtual double Cost(const Eigen::VectorXd& x) = 0;
};

struct LevenbergMarquardtOptions {
  // Trial steps (accepted or rejected) before giving up; the paper's full-energy IK averaged
  // 10.4 iterations per frame and its feature-only IK 24.1 (§4.2).
  int max_iterations = 50;
  // lambda_0; small, so that the first steps are nearly Gauss-Newton (Nielsen suggests
  // 1e-6..1 times max diag(JtJ); we scale diag(JtJ) already).
  double initial_damping = 1e-4;
  // Bounds of lambda: beyond max_damping the steps are too small to matter (the step tolerance
  // then ends the solve); below min_damping LM is Gauss-Newton to machine precision.
  double min_damping = 1e-12;
  double max_damping = 1e16;
  // Clamp of the entries of D = diag(JtJ) (Ceres' defaults 1e-6 and 1e32).
  double min_diagonal = 1e-6;
  double max_diagonal = 1e32;
  // Accept a step when rho exceeds this (Ceres' min_relative_decrease).
  double min_gain_ratio = 1e-3;
  // Converged when max |Jtr| <= gradient_tolerance * max |Jtr(x0)| (relative, as Ceres).
  double gradient_tolerance = 1e-10;
  // Converged when ||h|| <= step_tolerance * (||x|| + step_tolerance) (Ceres' parameter_tolerance).
  double step_tolerance = 1e-10;
  // Converged when an accepted step lowers E by at most cost_change_tolerance * E (Ceres'
  // function_tolerance is 1e-6; tracking needs sub-millimetre, so tighter).
  double cost_change_tolerance = 1e-10;

  // InputError (naming "LevenbergMarquardtOptions") for a value out of range.
  void Check() const;
};

enum class SolverTermination {
  kGradientTolerance,       // converged: the gradient vanished
  kStepTolerance,           // converged: the step became negligible
  kCostChangeTolerance,     // converged: the cost stopped decreasing
  kMaxIterations,           // not converged, but x is the best point found
  kNonFiniteLinearization,  // the problem returned a non-finite JtJ, Jtr or cost; x not moved by it
  kNonFiniteStep,           // the linear solve produced a non-finite step; never applied
  kLinearSolverFailure,     // the damped system was not positive definite (an indefinite JtJ)
};

const char* ToString(SolverTermination termination);

struct LevenbergMarquardtSummary {
  SolverTermination termination = SolverTermination::kMaxIterations;
  int iterations = 0;  // linear solves (trial steps)
  int accepted = 0;    // accepted steps
  double initial_cost = 0;
  double final_cost = 0;
  double final_damping = 0;

  bool IsConverged() const;
  // Converged or out of iterations: x holds a finite point no worse than the start.
  bool IsSolutionUsable() const;
  // One line: "LM: converged (cost change) after 7 iterations (6 accepted), cost 1.2e-01
  // -> 3.4e-09".
  std::string BriefReport() const;
};

// Holds the buffers of the iteration, so that a tracker solving every frame allocates nothing
// after the first solve of a given size.
class LevenbergMarquardt {
 public:
  explicit LevenbergMarquardt(const LevenbergMarquardtOptions& options = {});

  const LevenbergMarquardtOptions& options() const { return options_; }

  // Minimizes problem from x (size NumParameters()); x holds the best accepted point on return
  // whatever the termination (the start when nothing was accepted).
  LevenbergMarquardtSummary Solve(LeastSquaresProblem& problem, Eigen::VectorXd& x);

 private:
  LevenbergMarquardtOptions options_;
  NormalEquations equations_;
  Eigen::MatrixXd damped_;
  Eigen::LLT<Eigen::MatrixXd> cholesky_;
  Eigen::VectorXd step_;
  Eigen::VectorXd jtj_step_;
  Eigen::VectorXd trial_;
};

}  // namespace bodies
