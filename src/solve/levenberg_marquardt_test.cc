#include "solve/levenberg_marquardt.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/error.h"

namespace bodies {
namespace {

// Rosenbrock's valley as least squares: r = (10 (x1 - x0^2), 1 - x0), minimum 0 at (1, 1).
class Rosenbrock : public LeastSquaresProblem {
 public:
  int NumParameters() const override { return 2; }
  void Linearize(const Eigen::VectorXd& x, NormalEquations& eq) override {
    RowMajorMatrixXd j(2, 2);
    j << -20 * x[0], 10, -1, 0;
    eq.AddResiduals(Residuals(x), j, 1.0);
  }
  double Cost(const Eigen::VectorXd& x) override { return Residuals(x).squaredNorm(); }

 private:
  static Eigen::VectorXd Residuals(const Eigen::VectorXd& x) {
    return Eigen::Vector2d(10 * (x[1] - x[0] * x[0]), 1 - x[0]);
  }
};

// A planar chain of links with lengths falling geometrically (1, 0.1, 0.01, ...): the end angles
// barely move anything, so JtJ spans many orders of magnitude, like a body's finger-tip bones
// behind the spine. Residuals: every joint position against its position at the true angles.
class PlanarChain : public LeastSquaresProblem {
 public:
  PlanarChain(int links, double ratio) : lengths_(links) {
    for (int i = 0; i < links; ++i) lengths_[i] = std::pow(ratio, i);
    truth_ = Eigen::VectorXd::LinSpaced(links, 0.3, -0.6);
    targets_ = Positions(truth_);
  }
  const Eigen::VectorXd& truth() const { return truth_; }
  int NumParameters() const override { return static_cast<int>(lengths_.size()); }
  void Linearize(const Eigen::VectorXd& x, NormalEquations& eq) override {
    const int n = NumParameters();
    const Eigen::VectorXd positions = Positions(x);
    RowMajorMatrixXd j = RowMajorMatrixXd::Zero(2 * n, n);
    // Joint i's position depends on angles 0..i: d p_i / d theta_k = perp(p_i - p_{k-1}).
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k <= i; ++k) {
        const Eigen::Vector2d base =
            k == 0 ? Eigen::Vector2d::Zero().eval() : positions.segment<2>(2 * (k - 1)).eval();
        const Eigen::Vector2d arm = positions.segment<2>(2 * i) - base;
        j(2 * i, k) = -arm.y();
        j(2 * i + 1, k) = arm.x();
      }
    }
    eq.AddResiduals(positions - targets_, j, 1.0);
  }
  double Cost(const Eigen::VectorXd& x) override { return (Positions(x) - targets_).squaredNorm(); }

 private:
  Eigen::VectorXd Positions(const Eigen::VectorXd& angles) const {
    const int n = NumParameters();
    Eigen::VectorXd p(2 * n);
    Eigen::Vector2d at = Eigen::Vector2d::Zero();
    double heading = 0;
    for (int i = 0; i < n; ++i) {
      heading += angles[i];
      at += lengths_[i] * Eigen::Vector2d(std::cos(heading), std::sin(heading));
      p.segment<2>(2 * i) = at;
    }
    return p;
  }
  std::vector<double> lengths_;
  Eigen::VectorXd truth_;
  Eigen::VectorXd targets_;
};

// Returns fixed normal equations, whatever x: lets a test hand the solver NaN, overflow or an
// indefinite system.
class FixedSystem : public LeastSquaresProblem {
 public:
  FixedSystem(Eigen::MatrixXd jtj, Eigen::VectorXd jtr, double cost)
      : jtj_(std::move(jtj)), jtr_(std::move(jtr)), cost_(cost) {}
  int NumParameters() const override { return static_cast<int>(jtr_.size()); }
  void Linearize(const Eigen::VectorXd&, NormalEquations& eq) override {
    eq.JtJ = jtj_;
    eq.Jtr = jtr_;
    eq.cost = cost_;
  }
  double Cost(const Eigen::VectorXd&) override { return cost_; }

 private:
  Eigen::MatrixXd jtj_;
  Eigen::VectorXd jtr_;
  double cost_;
};

TEST(LevenbergMarquardt, SolvesRosenbrockFromTheClassicStart) {
  Rosenbrock problem;
  Eigen::VectorXd x = Eigen::Vector2d(-1.2, 1.0);
  LevenbergMarquardt solver;
  const LevenbergMarquardtSummary summary = solver.Solve(problem, x);
  EXPECT_TRUE(summary.IsConverged()) << summary.BriefReport();
  EXPECT_NEAR(x[0], 1.0, 1e-8);
  EXPECT_NEAR(x[1], 1.0, 1e-8);
  EXPECT_NEAR(summary.initial_cost, 24.2, 1e-12);  // 10^2 (1 - 1.44)^2 + 2.2^2
  EXPECT_LT(summary.final_cost, 1e-16);
  EXPECT_LT(summary.iterations, 50);
}

TEST(LevenbergMarquardt, RecoversAnIllConditionedChain) {
  // Link lengths 1 .. 1e-5: the diagonal of JtJ spans ~10 orders of magnitude, far beyond what
  // undamped Gauss-Newton from a zero pose handles gracefully.
  PlanarChain problem(6, 0.1);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  LevenbergMarquardtOptions options;
  options.max_iterations = 200;
  LevenbergMarquardt solver(options);
  const LevenbergMarquardtSummary summary = solver.Solve(problem, x);
  EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  EXPECT_LT(summary.final_cost, 1e-18) << summary.BriefReport();
  // The first angles are well determined; the last link (1e-5 long) only to ~1e-5 rad relative
  // to its 1e-5 m arm, so its tolerance is looser.
  EXPECT_LT((x - problem.truth()).head<4>().cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(std::abs(x[5] - problem.truth()[5]), 1e-3);
}

TEST(LevenbergMarquardt, NaNLinearizationTerminatesAndLeavesXUnchanged) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  FixedSystem problem(Eigen::Matrix2d::Identity(), Eigen::Vector2d(nan, 1.0), 1.0);
  Eigen::VectorXd x = Eigen::Vector2d(0.25, -0.5);
  LevenbergMarquardt solver;
  const LevenbergMarquardtSummary summary = solver.Solve(problem, x);
  EXPECT_EQ(summary.termination, SolverTermination::kNonFiniteLinearization);
  EXPECT_FALSE(summary.IsSolutionUsable());
  EXPECT_EQ(summary.accepted, 0);
  EXPECT_EQ(x[0], 0.25);
  EXPECT_EQ(x[1], -0.5);
}

TEST(LevenbergMarquardt, OverflowingStepIsReportedAndNeverApplied) {
  // JtJ ~ 1e-300 with the 1e-6 diagonal floor gives a damped system ~1e-10; a gradient of 1e300
  // then overflows the step to infinity.
  FixedSystem problem(Eigen::Matrix2d::Identity() * 1e-300, Eigen::Vector2d(1e300, 1e300), 1.0);
  Eigen::VectorXd x = Eigen::Vector2d(1.0, 2.0);
  LevenbergMarquardt solver;
  const LevenbergMarquardtSummary summary = solver.Solve(problem, x);
  EXPECT_EQ(summary.termination, SolverTermination::kNonFiniteStep);
  EXPECT_EQ(x[0], 1.0);
  EXPECT_EQ(x[1], 2.0);
}

TEST(LevenbergMarquardt, IndefiniteSystemIsALinearSolverFailure) {
  FixedSystem problem(-Eigen::Matrix2d::Identity(), Eigen::Vector2d(1.0, 1.0), 1.0);
  Eigen::VectorXd x = Eigen::Vector2d::Zero();
  LevenbergMarquardt solver;
  const LevenbergMarquardtSummary summary = solver.Solve(problem, x);
  EXPECT_EQ(summary.termination, SolverTermination::kLinearSolverFailure);
  EXPECT_EQ(x.squaredNorm(), 0.0);
}

TEST(LevenbergMarquardt, StopsAtMaxIterationsWithALowerCost) {
  Rosenbrock problem;
  Eigen::VectorXd x = Eigen::Vector2d(-1.2, 1.0);
  LevenbergMarquardtOptions options;
  options.max_iterations = 6;
  LevenbergMarquardt solver(options);
  const LevenbergMarquardtSummary summary = solver.Solve(problem, x);
  EXPECT_EQ(summary.termination, SolverTermination::kMaxIterations);
  EXPECT_EQ(summary.iterations, 6);
  EXPECT_TRUE(summary.IsSolutionUsable());
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  EXPECT_NEAR(summary.final_cost, problem.Cost(x), 1e-12);
  EXPECT_NE(summary.BriefReport().find("max iterations after 6 iterations"), std::string::npos)
      << summary.BriefReport();
}

TEST(LevenbergMarquardt, ZeroGradientAtTheStartConvergesImmediately) {
  Rosenbrock problem;
  Eigen::VectorXd x = Eigen::Vector2d(1.0, 1.0);
  LevenbergMarquardt solver;
  const LevenbergMarquardtSummary summary = solver.Solve(problem, x);
  EXPECT_EQ(summary.termination, SolverTermination::kGradientTolerance);
  EXPECT_EQ(summary.iterations, 0);
}

TEST(LevenbergMarquardtOptions, CheckRejectsOutOfRangeValues) {
  LevenbergMarquardtOptions options;
  EXPECT_NO_THROW(options.Check());
  options.max_iterations = 0;
  EXPECT_THROW(options.Check(), InputError);
  options = {};
  options.initial_damping = -1;
  EXPECT_THROW(options.Check(), InputError);
  options = {};
  options.min_gain_ratio = 1.5;
  EXPECT_THROW(LevenbergMarquardt{options}, InputError);
  try {
    options.Check();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("LevenbergMarquardtOptions: min_gain_ratio"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace bodies
