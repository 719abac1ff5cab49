#include "solve/shape_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"

namespace bodies {
namespace {

constexpr const char* kOptionsName = "ShapeSolverOptions";
// Blendshape weights live in [0, 1] (DESIGN.md, §2.7 "keep the blendshape weights in [0, 1]").
constexpr double kLowerBound = 0;
constexpr double kUpperBound = 1;
// IRLS starts from the centre of the box: a weight that reaches 0 can never leave it again.
constexpr double kReweightingStart = 0.5;
// LDLT pivots below this fraction of the largest one (times S) mean a numerically singular
// system: the solve would return noise, so it is reported instead.
constexpr double kRelativePivotTolerance = std::numeric_limits<double>::epsilon();
// Active-set changes (a weight held or released) before the exact step hands back to SOR: the
// method usually needs fewer than S; degenerate problems could cycle without a limit.
constexpr int kActiveSetChangesPerWeight = 2;

void Require(bool condition, const char* problem) {
  if (!condition) ThrowInputError(kOptionsName, problem);
}

double Clip(double value) { return std::clamp(value, kLowerBound, kUpperBound); }

const char* ToString(ShapeRegularization regularization) {
  return regularization == ShapeRegularization::kL1 ? "L1" : "L2";
}

const char* ToString(ShapeSolverMethod method) {
  switch (method) {
    case ShapeSolverMethod::kGaussNewton:
      return "Gauss-Newton";
    case ShapeSolverMethod::kProjectedSor:
      return "SOR";
    case ShapeSolverMethod::kReweightedGaussNewton:
      return "IRLS";
  }
  return "unknown";
}

}  // namespace

void ShapeSolverOptions::Check() const {
  Require(std::isfinite(regularization_weight) && regularization_weight >= 0,
          "regularization_weight must be >= 0");
  Require(relaxation > 0 && relaxation < 2, "relaxation (SOR omega) must be in (0, 2)");
  Require(std::isfinite(tolerance) && tolerance >= 0, "tolerance must be >= 0");
  Require(max_sweeps >= 1, "max_sweeps must be >= 1");
  Require(active_set_interval >= 0, "active_set_interval must be >= 0");
  Require(max_reweightings >= 1, "max_reweightings must be >= 1");
  Require(std::isfinite(reweighting_floor) && reweighting_floor > 0,
          "reweighting_floor must be > 0");
  Require(method != ShapeSolverMethod::kGaussNewton || regularization == ShapeRegularization::kL2,
          "the Gauss-Newton method solves only the L2 regularization");
  Require(method != ShapeSolverMethod::kReweightedGaussNewton ||
              regularization == ShapeRegularization::kL1,
          "the reweighted Gauss-Newton method solves only the L1 regularization");
}

const char* ToString(ShapeTermination termination) {
  switch (termination) {
    case ShapeTermination::kConverged:
      return "converged";
    case ShapeTermination::kMaxIterations:
      return "max iterations";
    case ShapeTermination::kNonFiniteInput:
      return "non-finite input";
    case ShapeTermination::kNonFiniteSolution:
      return "non-finite solution";
    case ShapeTermination::kLinearSolverFailure:
      return "linear solver failure";
  }
  return "unknown";
}

bool ShapeSolverSummary::IsSolutionUsable() const {
  return (termination == ShapeTermination::kConverged ||
          termination == ShapeTermination::kMaxIterations) &&
         std::isfinite(final_objective);
}

std::string ShapeSolverSummary::BriefReport() const {
  char line[256];
  std::snprintf(line, sizeof line,
                "shape %s %s: %s after %d iterations, F %.3e -> %.3e, %d at 0, %d at 1",
                ToString(regularization), ToString(method), ToString(termination), iterations,
                initial_objective, final_objective, num_at_lower_bound, num_at_upper_bound);
  return line;
}

ShapeSolver::ShapeSolver(const ShapeSolverOptions& options) : options_(options) {
  options_.Check();
}

double ShapeSolver::Objective(const ShapeQuadratic& energy,
                              const Eigen::Ref<const Eigen::VectorXd>& s) const {
  const double penalty = options_.regularization == ShapeRegularization::kL2
                             ? s.squaredNorm()  // Eq. 15
                             : s.lpNorm<1>();   // Eq. 16
  return energy.Evaluate(s) + options_.regularization_weight * penalty;
}

ShapeSolverSummary ShapeSolver::Solve(const ShapeQuadratic& energy, Eigen::VectorXd& s) {
  const int n = energy.size();
  BODIES_CHECK(energy.A.rows() == n && energy.A.cols() == n, "ShapeQuadratic A is not S x S");
  BODIES_CHECK(s.size() == n || s.size() == 0, "start shape sized differently from the energy");
  if (s.size() == 0) s.setZero(n);

  ShapeSolverSummary summary;
  summary.regularization = options_.regularization;
  summary.method = options_.method;
  if (!energy.AllFinite() || !s.allFinite()) {
    summary.termination = ShapeTermination::kNonFiniteInput;
    summary.initial_objective = summary.final_objective = std::numeric_limits<double>::quiet_NaN();
    return summary;
  }
  start_ = s;
  if (n == 0) {
    summary.termination = ShapeTermination::kConverged;
    summary.initial_objective = summary.final_objective = energy.c;
    return summary;
  }
  switch (options_.method) {
    case ShapeSolverMethod::kGaussNewton:
      SolveGaussNewton(energy, s, summary);
      break;
    case ShapeSolverMethod::kProjectedSor:
      SolveProjectedSor(energy, s, summary);
      break;
    case ShapeSolverMethod::kReweightedGaussNewton:
      SolveReweighted(energy, s, summary);
      break;
  }
  if (!s.allFinite()) {
    s = start_;
    summary.termination = ShapeTermination::kNonFiniteSolution;
  }
  summary.final_objective = Objective(energy, s);
  summary.num_at_lower_bound = static_cast<int>((s.array() == kLowerBound).count());
  summary.num_at_upper_bound = static_cast<int>((s.array() == kUpperBound).count());
  return summary;
}

bool ShapeSolver::Factorize() {
  ldlt_.compute(system_);
  if (ldlt_.info() != Eigen::Success) return false;
  const auto pivots = ldlt_.vectorD();
  const double largest = pivots.cwiseAbs().maxCoeff();
  const double smallest_allowed =
      kRelativePivotTolerance * static_cast<double>(pivots.size()) * largest;
  return largest > 0 && pivots.minCoeff() > smallest_allowed;
}

// Eq. 15 unbounded: grad F = 2 (A s - r) + 2 gamma3 s = 0.
void ShapeSolver::SolveGaussNewton(const ShapeQuadratic& energy, Eigen::VectorXd& s,
                                   ShapeSolverSummary& summary) {
  summary.initial_objective = Objective(energy, s);
  summary.iterations = 1;
  system_ = energy.A;
  system_.diagonal().array() += options_.regularization_weight;
  if (!Factorize()) {
    summary.termination = ShapeTermination::kLinearSolverFailure;
    return;
  }
  s = ldlt_.solve(energy.r);
  summary.termination = ShapeTermination::kConverged;
}

void ShapeSolver::SolveProjectedSor(const ShapeQuadratic& energy, Eigen::VectorXd& s,
                                    ShapeSolverSummary& summary) {
  // F on the box as s^T Q s - 2 s^T q + c: the L2 term joins Q, the L1 term (= gamma3 1^T s on
  // the box) joins q.
  const double gamma3 = options_.regularization_weight;
  const bool l2 = options_.regularization == ShapeRegularization::kL2;
  system_ = energy.A;
  if (l2) system_.diagonal().array() += gamma3;
  rhs_ = energy.r;
  if (!l2) rhs_.array() -= gamma3 / 2;

  s = s.unaryExpr(&Clip);
  summary.initial_objective = Objective(energy, s);
  const double omega = options_.relaxation;
  const int n = energy.size();
  summary.termination = ShapeTermination::kMaxIterations;
  for (int sweep = 1; sweep <= options_.max_sweeps; ++sweep) {
    summary.iterations = sweep;
    double largest_change = 0;
    for (int k = 0; k < n; ++k) {
      const double curvature = system_(k, k);
      // g_k = q_k - sum_{j != k} Q_kj s_j; the 1-D minimiser of Q_kk t^2 - 2 g_k t is g_k / Q_kk.
      // Q is symmetric, so its column k (contiguous) is its row k.
      const double g = rhs_[k] - system_.col(k).dot(s) + curvature * s[k];
      double updated;
      if (curvature > 0) {
        updated = Clip((1 - omega) * s[k] + omega * (g / curvature));
      } else {
        // No data on this blendshape and no L2 term: F is linear in s_k; take the better bound.
        updated = g > 0 ? kUpperBound : kLowerBound;
      }
      largest_change = std::max(largest_change, std::abs(updated - s[k]));
      s[k] = updated;
    }
    if (!std::isfinite(largest_change)) {
      summary.termination = ShapeTermination::kNonFiniteSolution;
      return;
    }
    if (largest_change <= options_.tolerance) {
      summary.termination = ShapeTermination::kConverged;
      return;
    }
    if (options_.active_set_interval > 0 && sweep % options_.active_set_interval == 0) {
      const bool optimal = SolveOnActiveSet(s);
      s = candidate_;
      if (optimal) {
        summary.termination = ShapeTermination::kConverged;
        return;
      }
    }
  }
}

// A primal active-set method on the box (Nocedal & Wright, "Numerical Optimization", 2nd ed.,
// Algorithm 16.3), started from SOR's iterate with its weights on the bounds held there.
bool ShapeSolver::SolveOnActiveSet(const Eigen::VectorXd& s) {
  const int n = static_cast<int>(s.size());
  candidate_ = s;
  is_free_.assign(n, 1);
  for (int k = 0; k < n; ++k) is_free_[k] = s[k] != kLowerBound && s[k] != kUpperBound;
  free_system_.resize(n, n);
  free_rhs_.resize(n);
  for (int change = 0; change < kActiveSetChangesPerWeight * n; ++change) {
    free_.clear();
    for (int k = 0; k < n; ++k) {
      if (is_free_[k]) free_.push_back(k);
    }
    const int m = static_cast<int>(free_.size());
    if (m > 0) {
      // The minimiser over the free weights with the others held: Q_FF x = q_F - Q_FB s_B
      // (previous_ is candidate_ with the free weights zeroed, so Q_k. previous_ = (Q_FB s_B)_k).
      previous_ = candidate_;
      for (int k : free_) previous_[k] = 0;
      for (int a = 0; a < m; ++a) {
        free_rhs_[a] = rhs_[free_[a]] - system_.col(free_[a]).dot(previous_);
        for (int b = 0; b < m; ++b) free_system_(a, b) = system_(free_[a], free_[b]);
      }
      // In place on the block: no allocation once the buffers have their size.
      Eigen::Ref<Eigen::MatrixXd> block = free_system_.topLeftCorner(m, m);
      Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> cholesky(block);
      if (cholesky.info() != Eigen::Success) return false;
      auto x = free_rhs_.head(m);
      cholesky.solveInPlace(x);
      if (!x.allFinite()) return false;
      // Towards x as far as the box allows; F is convex and decreasing along the way. The first
      // weight to reach its bound joins the held ones.
      double step = 1;
      int blocking = -1;
      for (int a = 0; a < m; ++a) {
        if (x[a] >= kLowerBound && x[a] <= kUpperBound) continue;
        const double from = candidate_[free_[a]];
        const double bound = x[a] < kLowerBound ? kLowerBound : kUpperBound;
        const double reach = (bound - from) / (x[a] - from);  // in [0, 1): from is in the box
        if (reach < step) {
          step = reach;
          blocking = a;
        }
      }
      for (int a = 0; a < m; ++a) {
        const int k = free_[a];
        candidate_[k] = Clip(candidate_[k] + step * (x[a] - candidate_[k]));
      }
      if (blocking >= 0) {
        const int k = free_[blocking];
        candidate_[k] = x[blocking] < kLowerBound ? kLowerBound : kUpperBound;
        is_free_[k] = false;
        continue;
      }
    }
    // Optimal on this active set; KKT at the held weights: the 1-D minimiser must not move into
    // the box by more than the tolerance (the sweep's test). Release the worst offender.
    int worst = -1;
    double worst_move = options_.tolerance;
    for (int k = 0; k < n; ++k) {
      if (is_free_[k]) continue;
      const double curvature = system_(k, k);
      const double pull = rhs_[k] - system_.col(k).dot(candidate_);  // -gradient / 2
      const double inward = candidate_[k] == kLowerBound ? pull : -pull;
      const double move = curvature > 0
                              ? inward / curvature
                              : (inward > 0 ? std::numeric_limits<double>::infinity() : 0);
      if (move > worst_move) {
        worst_move = move;
        worst = k;
      }
    }
    if (worst < 0) return true;
    is_free_[worst] = true;
  }
  return false;
}

void ShapeSolver::SolveReweighted(const ShapeQuadratic& energy, Eigen::VectorXd& s,
                                  ShapeSolverSummary& summary) {
  summary.initial_objective = Objective(energy, s);
  const double gamma3 = options_.regularization_weight;
  const int n = energy.size();
  s.setConstant(kReweightingStart);
  // Weights held at the upper bound. Clipping alone ignores that the others would move with a
  // weight stopped at 1 (up to 8 % above the optimum on the tests' problems); holding it there and
  // solving for the rest gives the bounded optimum of each reweighted problem on that side. The
  // lower bound needs no such care: a weight clipped to 0 gets the weight 1 / eps and stays.
  held_.assign(n, false);
  summary.termination = ShapeTermination::kMaxIterations;
  for (int iteration = 1; iteration <= options_.max_reweightings; ++iteration) {
    summary.iterations = iteration;
    // gamma3 |s_k| <= gamma3 (s_k^2 / (2 |s'_k|) + |s'_k| / 2): an L2 term of weight
    // gamma3 / (2 max(|s'_k|, eps)) on each weight, tight at s' (Eq. 16 by majorisation).
    system_ = energy.A;
    rhs_ = energy.r;
    for (int k = 0; k < n; ++k) {
      system_(k, k) += gamma3 / (2 * std::max(std::abs(s[k]), options_.reweighting_floor));
    }
    // s_k = 1 moves its coupling to the right-hand side (all held columns first: each
    // subtraction touches every row) and leaves the row trivial.
    for (int k = 0; k < n; ++k) {
      if (held_[k]) rhs_ -= energy.A.col(k) * kUpperBound;
    }
    for (int k = 0; k < n; ++k) {
      if (!held_[k]) continue;
      system_.row(k).setZero();
      system_.col(k).setZero();
      system_(k, k) = 1;
      rhs_[k] = kUpperBound;
    }
    if (!Factorize()) {
      s = start_;
      summary.termination = ShapeTermination::kLinearSolverFailure;
      return;
    }
    previous_ = s;
    s = ldlt_.solve(rhs_);
    s = s.unaryExpr(&Clip);
    if (!s.allFinite()) {
      summary.termination = ShapeTermination::kNonFiniteSolution;
      return;
    }
    // Hold the weights that reached 1; release a held one whose pull on the box objective
    // (r_k - (A s)_k - gamma3 / 2, minus half its gradient) points back inside.
    bool held_changed = false;
    for (int k = 0; k < n; ++k) {
      const bool hold = s[k] == kUpperBound &&
                        (!held_[k] || energy.r[k] - energy.A.col(k).dot(s) - gamma3 / 2 > 0);
      held_changed = held_changed || hold != held_[k];
      held_[k] = hold;
    }
    if (!held_changed && (s - previous_).lpNorm<Eigen::Infinity>() <= options_.tolerance) {
      summary.termination = ShapeTermination::kConverged;
      return;
    }
  }
}

}  // namespace bodies
