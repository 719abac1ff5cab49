#include "solve/shape_solver.h"

#include <gtest/gtest.h>

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/error.h"

namespace bodies {
namespace {

constexpr int kShapes = 8;  // small enough to enumerate all 3^8 active sets
constexpr int kRows = 24;

// A least-squares problem ||J s - y||^2 in quadratic form. Its columns are random (well
// conditioned) or a common column plus a small perturbation (nearly collinear, like blendshapes
// that all widen the same body parts); y comes from weights spread over [-0.6, 1.6], so the
// bounded optimum has weights on both bounds and inside (by default).
ShapeQuadratic RandomProblem(unsigned seed, double collinearity, double lowest = -0.6,
                             double highest = 1.6) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> weight(lowest, highest);
  const Eigen::VectorXd common = Eigen::VectorXd::NullaryExpr(kRows, [&] { return normal(rng); });
  Eigen::MatrixXd j(kRows, kShapes);
  for (int k = 0; k < kShapes; ++k) {
    const Eigen::VectorXd own = Eigen::VectorXd::NullaryExpr(kRows, [&] { return normal(rng); });
    j.col(k) = collinearity * common + (1 - collinearity) * own;
  }
  const Eigen::VectorXd truth = Eigen::VectorXd::NullaryExpr(kShapes, [&] { return weight(rng); });
  const Eigen::VectorXd y =
      j * truth + 0.01 * Eigen::VectorXd::NullaryExpr(kRows, [&] { return normal(rng); });
  return {j.transpose() * j, j.transpose() * y, y.squaredNorm()};
}

// Blendshapes that each move one region overlapping its neighbours' (Gaussian bumps of the given
// width, in units of their spacing, sampled 3 per unit): Q is banded and Laplacian-like, with a
// condition number of 1.8e3 for width 1 and S = 8. Weights drawn from [0.1, 0.9]: the optimum is
// mostly inside the box.
ShapeQuadratic OverlappingProblem(unsigned seed, double width) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> weight(0.1, 0.9);
  constexpr int kSamplesPerShape = 3;
  const int rows = kSamplesPerShape * kShapes;
  Eigen::MatrixXd j(rows, kShapes);
  for (int i = 0; i < rows; ++i) {
    for (int k = 0; k < kShapes; ++k) {
      const double x = static_cast<double>(i) / kSamplesPerShape - k;
      j(i, k) = std::exp(-x * x / (2 * width * width));
    }
  }
  const Eigen::VectorXd truth = Eigen::VectorXd::NullaryExpr(kShapes, [&] { return weight(rng); });
  const Eigen::VectorXd y =
      j * truth + 0.01 * Eigen::VectorXd::NullaryExpr(rows, [&] { return normal(rng); });
  return {j.transpose() * j, j.transpose() * y, y.squaredNorm()};
}

// The bounded optimum of F = s^T Q s - 2 s^T q + c on [0, 1]^S computed differently from the
// solvers: every assignment of each weight to {0, free, 1}, the free ones solved exactly; the
// optimum is the feasible candidate of least F (its own active set yields it).
Eigen::VectorXd EnumerateActiveSets(const Eigen::MatrixXd& q_matrix, const Eigen::VectorXd& q) {
  const int n = static_cast<int>(q.size());
  int combinations = 1;
  for (int k = 0; k < n; ++k) combinations *= 3;
  Eigen::VectorXd best;
  double best_value = std::numeric_limits<double>::infinity();
  Eigen::VectorXd s(n);
  for (int code = 0; code < combinations; ++code) {
    std::vector<int> free;
    int rest = code;
    for (int k = 0; k < n; ++k, rest /= 3) {
      const int state = rest % 3;  // 0: at 0, 1: at 1, 2: free
      s[k] = state == 1 ? 1.0 : 0.0;
      if (state == 2) free.push_back(k);
    }
    const int m = static_cast<int>(free.size());
    if (m > 0) {
      Eigen::MatrixXd sub(m, m);
      Eigen::VectorXd rhs(m);
      for (int a = 0; a < m; ++a) {
        rhs[a] = q[free[a]] - q_matrix.row(free[a]).dot(s);
        for (int b = 0; b < m; ++b) sub(a, b) = q_matrix(free[a], free[b]);
      }
      const Eigen::VectorXd x = sub.colPivHouseholderQr().solve(rhs);
      for (int a = 0; a < m; ++a) s[free[a]] = x[a];
    }
    if ((s.array() < 0).any() || (s.array() > 1).any()) continue;
    const double value = s.dot(q_matrix * s) - 2 * s.dot(q);
    if (value < best_value) {
      best_value = value;
      best = s;
    }
  }
  return best;
}

// The reference of each regularization: L2 joins the matrix, L1 (= gamma3 sum s on the box)
// the right-hand side.
Eigen::VectorXd Reference(const ShapeQuadratic& e, ShapeRegularization regularization,
                          double gamma3) {
  if (regularization == ShapeRegularization::kL2) {
    return EnumerateActiveSets(e.A + gamma3 * Eigen::MatrixXd::Identity(e.size(), e.size()), e.r);
  }
  return EnumerateActiveSets(e.A, e.r.array() - gamma3 / 2);
}

ShapeSolverOptions Sor(ShapeRegularization regularization, double gamma3) {
  ShapeSolverOptions options;
  options.regularization = regularization;
  options.method = ShapeSolverMethod::kProjectedSor;
  options.regularization_weight = gamma3;
  return options;
}

double MaxError(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

TEST(ShapeSolver, L1DiagonalProblemIsTheClippedSoftThreshold) {
  // F = sum a_k s_k^2 - 2 r_k s_k + gamma3 |s_k|: s_k = clip(sign(r) max(|r| - gamma3/2, 0) / a).
  Eigen::VectorXd a(6), r(6);
  a << 2, 1, 4, 0.5, 3, 1;
  r << 1.5, 0.1, -2, 0.9, 0.2, 0.35;
  const double gamma3 = 0.5;
  ShapeQuadratic e{a.asDiagonal(), r, 3.0};
  Eigen::VectorXd expected(6);
  for (int k = 0; k < 6; ++k) {
    const double shrunk = std::copysign(std::max(std::abs(r[k]) - gamma3 / 2, 0.0), r[k]) / a[k];
    expected[k] = std::clamp(shrunk, 0.0, 1.0);
  }
  // Inside (0.625, 0.1), at 0 from shrinking (0.1 < 0.25) and from the sign (-2), at 1 (1.3).
  ASSERT_DOUBLE_EQ(expected[0], 0.625);
  ASSERT_EQ(expected[1], 0.0);
  ASSERT_EQ(expected[3], 1.0);

  Eigen::VectorXd s;
  ShapeSolver gauss_seidel([&] {
    ShapeSolverOptions o = Sor(ShapeRegularization::kL1, gamma3);
    o.relaxation = 1;
    return o;
  }());
  const ShapeSolverSummary summary = gauss_seidel.Solve(e, s);
  // Uncoupled coordinates: one exact sweep, a second to see nothing move.
  EXPECT_EQ(summary.termination, ShapeTermination::kConverged);
  EXPECT_EQ(summary.iterations, 2);
  EXPECT_LT(MaxError(s, expected), 1e-15);
  EXPECT_EQ(summary.num_at_lower_bound, 3);
  EXPECT_EQ(summary.num_at_upper_bound, 1);

  Eigen::VectorXd s_sor;
  ShapeSolver(Sor(ShapeRegularization::kL1, gamma3)).Solve(e, s_sor);
  EXPECT_LT(MaxError(s_sor, expected), 1e-9);

  ShapeSolverOptions irls = Sor(ShapeRegularization::kL1, gamma3);
  irls.method = ShapeSolverMethod::kReweightedGaussNewton;
  Eigen::VectorXd s_irls;
  EXPECT_TRUE(ShapeSolver(irls).Solve(e, s_irls).IsSolutionUsable());
  // Weights driven to 0 end near the floor eps = 1e-8 rather than exactly at 0.
  EXPECT_LT(MaxError(s_irls, expected), 1e-6);
}

TEST(ShapeSolver, L1SorMatchesActiveSetEnumeration) {
  int at_lower = 0, at_upper = 0;
  for (double collinearity : {0.0, 0.9}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      const ShapeQuadratic e = RandomProblem(seed, collinearity);
      const double gamma3 = 0.05 * e.A.diagonal().mean();
      const Eigen::VectorXd reference = Reference(e, ShapeRegularization::kL1, gamma3);
      Eigen::VectorXd s;
      const ShapeSolverSummary summary =
          ShapeSolver(Sor(ShapeRegularization::kL1, gamma3)).Solve(e, s);
      EXPECT_EQ(summary.termination, ShapeTermination::kConverged) << summary.BriefReport();
      // Tolerance 1e-9 on the sweep change; the error is larger by 1 / (1 - contraction).
      EXPECT_LT(MaxError(s, reference), 1e-7)
          << "seed " << seed << " collinearity " << collinearity;
      at_lower += summary.num_at_lower_bound;
      at_upper += summary.num_at_upper_bound;
    }
  }
  // The problems exercise both bounds (sparse solutions included).
  EXPECT_GE(at_lower, 8);
  EXPECT_GE(at_upper, 8);
}

TEST(ShapeSolver, BoundedL2SorMatchesActiveSetEnumeration) {
  for (double collinearity : {0.0, 0.9}) {
    for (unsigned seed = 11; seed <= 14; ++seed) {
      const ShapeQuadratic e = RandomProblem(seed, collinearity);
      const double gamma3 = 0.05 * e.A.diagonal().mean();
      Eigen::VectorXd s;
      const ShapeSolverSummary summary =
          ShapeSolver(Sor(ShapeRegularization::kL2, gamma3)).Solve(e, s);
      EXPECT_EQ(summary.termination, ShapeTermination::kConverged);
      EXPECT_LT(MaxError(s, Reference(e, ShapeRegularization::kL2, gamma3)), 1e-7) << seed;
    }
  }
}

TEST(ShapeSolver, ZeroRegularizationIsBoundedLeastSquares) {
  const ShapeQuadratic e = RandomProblem(21, 0.9);
  const Eigen::VectorXd reference = EnumerateActiveSets(e.A, e.r);
  for (ShapeRegularization regularization : {ShapeRegularization::kL1, ShapeRegularization::kL2}) {
    Eigen::VectorXd s;
    ShapeSolver(Sor(regularization, 0.0)).Solve(e, s);
    EXPECT_LT(MaxError(s, reference), 1e-7);
  }
}

TEST(ShapeSolver, GaussNewtonSolvesTheUnboundedRidgeSystem) {
  const ShapeQuadratic e = RandomProblem(31, 0.9);
  const double gamma3 = 0.01;
  ShapeSolverOptions options;
  options.regularization = ShapeRegularization::kL2;
  options.method = ShapeSolverMethod::kGaussNewton;
  options.regularization_weight = gamma3;
  Eigen::VectorXd s = Eigen::VectorXd::Constant(kShapes, 0.5);
  const ShapeSolverSummary summary = ShapeSolver(options).Solve(e, s);
  ASSERT_EQ(summary.termination, ShapeTermination::kConverged);
  // Reference by QR instead of LDLT: the gradient 2 ((A + gamma3 I) s - r) vanishes.
  const Eigen::MatrixXd system = e.A + gamma3 * Eigen::MatrixXd::Identity(kShapes, kShapes);
  const Eigen::VectorXd reference = system.colPivHouseholderQr().solve(e.r);
  EXPECT_LT(MaxError(s, reference), 1e-9 * reference.cwiseAbs().maxCoeff());
  EXPECT_LT(summary.final_objective, summary.initial_objective);
  // The unbounded optimum leaves [0, 1], and clamping it is worse than the bounded optimum.
  EXPECT_TRUE((s.array() < 0).any() || (s.array() > 1).any());
  ShapeSolver bounded(Sor(ShapeRegularization::kL2, gamma3));
  Eigen::VectorXd s_bounded;
  bounded.Solve(e, s_bounded);
  const Eigen::VectorXd clamped = s.cwiseMax(0.0).cwiseMin(1.0);
  EXPECT_LT(bounded.Objective(e, s_bounded), bounded.Objective(e, clamped) - 1e-3);
}

TEST(ShapeSolver, GaussNewtonReportsASingularSystemAndKeepsTheStart) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(3, 3);
  a(0, 0) = 1;  // two blendshapes without data and no regularization
  ShapeQuadratic e{a, Eigen::Vector3d(1, 0, 0), 1};
  ShapeSolverOptions options;
  options.regularization = ShapeRegularization::kL2;
  options.method = ShapeSolverMethod::kGaussNewton;
  Eigen::VectorXd s = Eigen::Vector3d(0.1, 0.2, 0.3);
  const ShapeSolverSummary summary = ShapeSolver(options).Solve(e, s);
  EXPECT_EQ(summary.termination, ShapeTermination::kLinearSolverFailure);
  EXPECT_FALSE(summary.IsSolutionUsable());
  EXPECT_EQ(s, Eigen::Vector3d(0.1, 0.2, 0.3));
}

TEST(ShapeSolver, SorWithoutDataOnABlendshapeTakesTheBetterBound) {
  // s_1 has no curvature: F is linear in it with slope 2 s_0 A_01 - 2 r_1 + gamma3.
  Eigen::Matrix2d a;
  a << 1, 0, 0, 0;
  ShapeQuadratic e{a, Eigen::Vector2d(0.5, 0.3), 0};
  Eigen::VectorXd s;
  const ShapeSolverSummary summary = ShapeSolver(Sor(ShapeRegularization::kL1, 0.2)).Solve(e, s);
  EXPECT_EQ(summary.termination, ShapeTermination::kConverged);
  EXPECT_NEAR(s[0], 0.4, 1e-9);  // (0.5 - 0.1) / 1
  EXPECT_EQ(s[1], 1.0);          // r_1 = 0.3 > gamma3 / 2
}

TEST(ShapeSolver, SorConvergesForEveryRelaxationInTheOpenInterval) {
  const ShapeQuadratic e = RandomProblem(41, 0.9);
  const double gamma3 = 0.02 * e.A.diagonal().mean();
  const Eigen::VectorXd reference = Reference(e, ShapeRegularization::kL1, gamma3);
  for (double omega : {0.3, 0.8, 1.0, 1.3, 1.6, 1.9}) {
    ShapeSolverOptions options = Sor(ShapeRegularization::kL1, gamma3);
    options.relaxation = omega;
    options.active_set_interval = 0;  // SOR alone
    options.max_sweeps = 100000;
    Eigen::VectorXd s;
    const ShapeSolverSummary summary = ShapeSolver(options).Solve(e, s);
    EXPECT_EQ(summary.termination, ShapeTermination::kConverged) << omega;
    EXPECT_LT(MaxError(s, reference), 1e-6) << omega;
    EXPECT_LE(summary.final_objective, summary.initial_objective) << omega;
  }
}

// Sweeps of SOR alone to the default tolerance.
int PlainSorSweeps(const ShapeQuadratic& e, double gamma3, double omega) {
  ShapeSolverOptions options = Sor(ShapeRegularization::kL1, gamma3);
  options.relaxation = omega;
  options.active_set_interval = 0;
  options.max_sweeps = 100000;
  Eigen::VectorXd s;
  const ShapeSolverSummary summary = ShapeSolver(options).Solve(e, s);
  EXPECT_EQ(summary.termination, ShapeTermination::kConverged) << omega;
  EXPECT_LT(MaxError(s, Reference(e, ShapeRegularization::kL1, gamma3)), 1e-6) << omega;
  return summary.iterations;
}

TEST(ShapeSolver, OverRelaxationNeedsFewerSweepsThanGaussSeidelOnOverlappingBlendshapes) {
  // Condition 1.8e3, optimum inside the box: Gauss-Seidel 3849 sweeps, omega 1.6: 920.
  const ShapeQuadratic e = OverlappingProblem(5, 1.0);
  const double gamma3 = 1e-3 * e.A.diagonal().mean();
  const int gauss_seidel = PlainSorSweeps(e, gamma3, 1.0);
  const int sor = PlainSorSweeps(e, gamma3, ShapeSolverOptions{}.relaxation);
  EXPECT_LT(3 * sor, gauss_seidel) << "SOR " << sor << " vs Gauss-Seidel " << gauss_seidel;
}

TEST(ShapeSolver, OverRelaxationDoesNotPayWhenOneCommonComponentDominates) {
  // Columns 0.9 common + 0.1 own (condition 2.8e3): the common direction converges at once and
  // over-relaxation overshoots it (Gauss-Seidel 2674 sweeps, omega 1.6: 9535). Documents why
  // the exact active-set step, not omega, is what makes the default fast.
  const ShapeQuadratic e = RandomProblem(51, 0.9, 0.1, 0.9);
  const double gamma3 = 1e-3 * e.A.diagonal().mean();
  EXPECT_GT(PlainSorSweeps(e, gamma3, ShapeSolverOptions{}.relaxation),
            PlainSorSweeps(e, gamma3, 1.0));
}

TEST(ShapeSolver, ActiveSetStepEndsIllConditionedSolvesAfterFewSweeps) {
  for (const ShapeQuadratic& e : {OverlappingProblem(5, 1.0), OverlappingProblem(6, 1.3),
                                  RandomProblem(51, 0.9, 0.1, 0.9), RandomProblem(52, 0.97)}) {
    const double gamma3 = 1e-3 * e.A.diagonal().mean();
    Eigen::VectorXd s;
    const ShapeSolverSummary summary =
        ShapeSolver(Sor(ShapeRegularization::kL1, gamma3)).Solve(e, s);
    EXPECT_EQ(summary.termination, ShapeTermination::kConverged);
    // Plain SOR needs hundreds to thousands of sweeps here; the first active-set try ends it.
    EXPECT_EQ(summary.iterations, ShapeSolverOptions{}.active_set_interval);
    EXPECT_LT(MaxError(s, Reference(e, ShapeRegularization::kL1, gamma3)), 1e-9);
  }
}

TEST(ShapeSolver, ReweightedGaussNewtonReachesTheL1Optimum) {
  // Seeds 61 and 63 have one weight at the upper bound, where clipping alone ended 8 % and 2.5 %
  // above the optimum; seeds 64-65 (weights drawn from [0.4, 2]) have several at once.
  for (unsigned seed = 61; seed <= 65; ++seed) {
    const ShapeQuadratic e =
        seed <= 63 ? RandomProblem(seed, 0.5) : RandomProblem(seed, 0.5, 0.4, 2.0);
    const double gamma3 = 0.05 * e.A.diagonal().mean();
    ShapeSolverOptions options = Sor(ShapeRegularization::kL1, gamma3);
    options.method = ShapeSolverMethod::kReweightedGaussNewton;
    ShapeSolver irls(options);
    Eigen::VectorXd s;
    const ShapeSolverSummary summary = irls.Solve(e, s);
    EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
    const Eigen::VectorXd reference = Reference(e, ShapeRegularization::kL1, gamma3);
    if (seed > 63) {
      EXPECT_GE((reference.array() == 1.0).count(), 3) << seed;
    }
    // Weights driven to 0 stop near the floor eps = 1e-8; the rest agree to the tolerance.
    EXPECT_LT(MaxError(s, reference), 1e-6) << seed;
    const double optimum = irls.Objective(e, reference);
    EXPECT_NEAR(summary.final_objective, optimum, 1e-6 * optimum) << seed;
  }
}

TEST(ShapeSolver, WarmStartAtTheOptimumConvergesInOneSweep) {
  const ShapeQuadratic e = RandomProblem(71, 0.9);
  const double gamma3 = 0.05 * e.A.diagonal().mean();
  ShapeSolver solver(Sor(ShapeRegularization::kL1, gamma3));
  Eigen::VectorXd s = Reference(e, ShapeRegularization::kL1, gamma3);
  const ShapeSolverSummary summary = solver.Solve(e, s);
  EXPECT_EQ(summary.termination, ShapeTermination::kConverged);
  EXPECT_EQ(summary.iterations, 1);
}

TEST(ShapeSolver, SweepLimitReportsAFeasibleUnconvergedIterate) {
  const ShapeQuadratic e = RandomProblem(81, 0.97);
  ShapeSolverOptions options = Sor(ShapeRegularization::kL1, 1e-3);
  options.max_sweeps = 2;
  Eigen::VectorXd s;
  const ShapeSolverSummary summary = ShapeSolver(options).Solve(e, s);
  EXPECT_EQ(summary.termination, ShapeTermination::kMaxIterations);
  EXPECT_EQ(summary.iterations, 2);
  EXPECT_TRUE(summary.IsSolutionUsable());
  EXPECT_TRUE((s.array() >= 0).all() && (s.array() <= 1).all());
  EXPECT_LT(summary.final_objective, summary.initial_objective);
}

TEST(ShapeSolver, NonFiniteInputIsReportedAndTheStartKept) {
  ShapeQuadratic e = RandomProblem(91, 0.0);
  e.A(2, 3) = e.A(3, 2) = std::numeric_limits<double>::quiet_NaN();
  for (ShapeSolverMethod method :
       {ShapeSolverMethod::kProjectedSor, ShapeSolverMethod::kReweightedGaussNewton}) {
    ShapeSolverOptions options = Sor(ShapeRegularization::kL1, 0.1);
    options.method = method;
    Eigen::VectorXd s = Eigen::VectorXd::Constant(kShapes, 0.25);
    const ShapeSolverSummary summary = ShapeSolver(options).Solve(e, s);
    EXPECT_EQ(summary.termination, ShapeTermination::kNonFiniteInput);
    EXPECT_FALSE(summary.IsSolutionUsable());
    EXPECT_EQ(s, Eigen::VectorXd::Constant(kShapes, 0.25));
  }
}

TEST(ShapeSolver, InvalidOptionsAreInputErrors) {
  const auto check = [](auto edit) {
    ShapeSolverOptions options;
    edit(options);
    EXPECT_THROW(ShapeSolver{options}, InputError);
  };
  check([](ShapeSolverOptions& o) { o.relaxation = 2.0; });
  check([](ShapeSolverOptions& o) { o.relaxation = 0.0; });
  check([](ShapeSolverOptions& o) { o.regularization_weight = -1; });
  check([](ShapeSolverOptions& o) { o.max_sweeps = 0; });
  check([](ShapeSolverOptions& o) {
    o.regularization = ShapeRegularization::kL1;
    o.method = ShapeSolverMethod::kGaussNewton;
  });
  check([](ShapeSolverOptions& o) {
    o.regularization = ShapeRegularization::kL2;
    o.method = ShapeSolverMethod::kReweightedGaussNewton;
  });
}

}  // namespace
}  // namespace bodies
