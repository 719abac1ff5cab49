#include "solve/normal_equations.h"

#include <gtest/gtest.h>

#include <random>

namespace bodies {
namespace {

// A random m x p Jacobian with roughly half of its entries exactly zero, like Skinner's rows.
RowMajorMatrixXd RandomSparseJacobian(int m, int p, std::mt19937& rng) {
  std::uniform_real_distribution<double> value(-1, 1);
  std::bernoulli_distribution keep(0.5);
  RowMajorMatrixXd j = RowMajorMatrixXd::Zero(m, p);
  for (int i = 0; i < m; ++i) {
    for (int c = 0; c < p; ++c) {
      if (keep(rng)) j(i, c) = value(rng);
    }
  }
  return j;
}

TEST(NormalEquations, DenseAndSparseAccumulationMatchDirectProducts) {
  std::mt19937 rng(5);
  const int m = 40;
  const int p = 9;
  const RowMajorMatrixXd j = RandomSparseJacobian(m, p, rng);
  const Eigen::VectorXd r = Eigen::VectorXd::LinSpaced(m, -1, 2);
  const double w = 0.7;
  NormalEquations dense(p);
  NormalEquations sparse(p);
  dense.AddResiduals(r, j, w);
  sparse.AddSparseResiduals(r, j, w);
  // A second block checks that sums accumulate rather than overwrite.
  dense.AddResiduals(r, j, w);
  sparse.AddSparseResiduals(r, j, w);
  const Eigen::MatrixXd expected_jtj = 2 * w * j.transpose() * j;
  const Eigen::VectorXd expected_jtr = 2 * w * j.transpose() * r;
  const double expected_cost = 2 * w * r.squaredNorm();
  // Only rounding differs between summation orders: 1e-12 on entries of size ~10.
  EXPECT_LT((dense.JtJ - expected_jtj).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((sparse.JtJ - expected_jtj).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((dense.Jtr - expected_jtr).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((sparse.Jtr - expected_jtr).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(dense.cost, expected_cost, 1e-12);
  EXPECT_NEAR(sparse.cost, expected_cost, 1e-12);
}

TEST(NormalEquations, BlockAndQuadraticTouchOnlyTheirColumns) {
  const int p = 6;
  NormalEquations eq(p);
  RowMajorMatrixXd a(2, 2);
  a << 1, 2, 3, 4;
  const Eigen::Vector2d d(0.5, -1);
  eq.AddResidualsToBlock(3, a * d, a, 2.0);
  NormalEquations quadratic(p);
  const Eigen::MatrixXd h = a.transpose() * a;
  quadratic.AddQuadraticToBlock(3, h, d, 2.0);
  // Both describe r = A d with weight 2 on columns 3..4.
  EXPECT_LT((eq.JtJ - quadratic.JtJ).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((eq.Jtr - quadratic.Jtr).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(eq.cost, 2 * (a * d).squaredNorm(), 1e-12);
  EXPECT_NEAR(quadratic.cost, eq.cost, 1e-12);
  EXPECT_EQ(eq.JtJ.block(0, 0, 3, p).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(eq.Jtr[5], 0.0);
  EXPECT_DOUBLE_EQ(eq.JtJ(3, 3), 2 * h(0, 0));
}

TEST(NormalEquations, ResetZeroesWithoutReallocating) {
  NormalEquations eq(4);
  eq.AddResiduals(Eigen::VectorXd::Ones(2), RowMajorMatrixXd::Ones(2, 4), 1.0);
  const double* storage = eq.JtJ.data();
  eq.Reset(4);
  EXPECT_EQ(eq.JtJ.data(), storage);
  EXPECT_EQ(eq.JtJ.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(eq.Jtr.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(eq.cost, 0.0);
  eq.Reset(7);
  EXPECT_EQ(eq.size(), 7);
  EXPECT_EQ(eq.JtJ.rows(), 7);
}

TEST(NormalEquations, AllFiniteDetectsNaN) {
  NormalEquations eq(3);
  EXPECT_TRUE(eq.AllFinite());
  eq.Jtr[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(eq.AllFinite());
}

}  // namespace
}  // namespace bodies
