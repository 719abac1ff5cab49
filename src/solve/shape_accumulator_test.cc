#include "solve/shape_accumulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/error.h"

namespace bodies {
namespace {

constexpr int kShapes = 5;
constexpr int kRows = 12;
// Sums of a few products of O(1) numbers: agreement to a few ulps of their size.
constexpr double kTolerance = 1e-12;

struct Frame {
  Eigen::MatrixXd J;  // kRows x kShapes
  Eigen::VectorXd y;  // kRows
};

std::vector<Frame> RandomFrames(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<Frame> frames(count);
  for (Frame& f : frames) {
    f.J = Eigen::MatrixXd::NullaryExpr(kRows, kShapes, [&] { return normal(rng); });
    f.y = Eigen::VectorXd::NullaryExpr(kRows, [&] { return normal(rng); });
  }
  return frames;
}

void Accumulate(const std::vector<Frame>& frames, ShapeAccumulator& accumulator) {
  for (const Frame& f : frames) {
    ASSERT_TRUE(
        accumulator.AddFrame(f.J.transpose() * f.J, f.J.transpose() * f.y, f.y.squaredNorm()));
  }
}

TEST(ShapeAccumulator, OfflineWeightingIsThePlainMeanOfTheFrames) {
  const std::vector<Frame> frames = RandomFrames(7, 1);
  ShapeAccumulator accumulator(kShapes, {.temporal_decay = 1.0});
  Accumulate(frames, accumulator);

  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(kShapes, kShapes);
  Eigen::VectorXd r = Eigen::VectorXd::Zero(kShapes);
  double c = 0;
  for (const Frame& f : frames) {
    a += f.J.transpose() * f.J;
    r += f.J.transpose() * f.y;
    c += f.y.squaredNorm();
  }
  const double count = static_cast<double>(frames.size());
  EXPECT_EQ(accumulator.num_frames(), 7);
  EXPECT_DOUBLE_EQ(accumulator.temporal_weight(), count);  // Eq. 12 with gamma = 1: w_t = t
  EXPECT_LT((accumulator.quadratic().A - a / count).cwiseAbs().maxCoeff(), kTolerance);
  EXPECT_LT((accumulator.quadratic().r - r / count).cwiseAbs().maxCoeff(), kTolerance);
  EXPECT_NEAR(accumulator.quadratic().c, c / count, kTolerance * c);
}

TEST(ShapeAccumulator, OnlineWeightingIsTheExplicitGeometricWeighting) {
  const double gamma = 0.7;
  const std::vector<Frame> frames = RandomFrames(6, 2);
  ShapeAccumulator accumulator(kShapes, {.temporal_decay = gamma});
  Accumulate(frames, accumulator);

  // Frame k of t = 6 weighs gamma^(t - 1 - k) / sum of those weights.
  const int t = static_cast<int>(frames.size());
  double total = 0;
  for (int k = 0; k < t; ++k) total += std::pow(gamma, t - 1 - k);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(kShapes, kShapes);
  Eigen::VectorXd r = Eigen::VectorXd::Zero(kShapes);
  double c = 0;
  for (int k = 0; k < t; ++k) {
    const double w = std::pow(gamma, t - 1 - k) / total;
    a += w * frames[k].J.transpose() * frames[k].J;
    r += w * frames[k].J.transpose() * frames[k].y;
    c += w * frames[k].y.squaredNorm();
  }
  EXPECT_NEAR(accumulator.temporal_weight(), total, kTolerance);
  EXPECT_LT((accumulator.quadratic().A - a).cwiseAbs().maxCoeff(), kTolerance);
  EXPECT_LT((accumulator.quadratic().r - r).cwiseAbs().maxCoeff(), kTolerance);
  EXPECT_NEAR(accumulator.quadratic().c, c, kTolerance * c);
}

TEST(ShapeAccumulator, EnergyIsTheWeightedMeanOfTheFramesSquaredResiduals) {
  const std::vector<Frame> frames = RandomFrames(4, 3);
  ShapeAccumulator accumulator(kShapes, {.temporal_decay = 1.0});
  Accumulate(frames, accumulator);
  const Eigen::VectorXd s = Eigen::VectorXd::LinSpaced(kShapes, 0.1, 0.9);
  double mean = 0;
  for (const Frame& f : frames) mean += (f.J * s - f.y).squaredNorm() / 4;
  EXPECT_NEAR(accumulator.quadratic().Evaluate(s), mean, kTolerance * mean);
}

TEST(ShapeAccumulator, LinearizationAtAShapeIsRewrittenInAbsoluteForm) {
  // A frame linearised at s0 in the NormalEquations convention: residual r0 + J (s - s0).
  const Frame f = RandomFrames(1, 4)[0];
  const Eigen::VectorXd s0 = Eigen::VectorXd::LinSpaced(kShapes, 0.2, 0.6);
  const Eigen::VectorXd r0 = f.J * s0 - f.y;
  NormalEquations equations(kShapes);
  equations.AddResiduals(r0, f.J, 1.0);

  ShapeAccumulator accumulator(kShapes, {.temporal_decay = 1.0});
  ASSERT_TRUE(accumulator.AddLinearization(equations, s0));
  for (double step : {0.0, 0.3, -0.5}) {
    const Eigen::VectorXd s = s0 + Eigen::VectorXd::Constant(kShapes, step);
    const double expected = (r0 + f.J * (s - s0)).squaredNorm();
    EXPECT_NEAR(accumulator.quadratic().Evaluate(s), expected, 1e-10 * expected) << step;
  }
}

TEST(ShapeAccumulator, NonFiniteFrameIsRejectedAndLeavesTheSumUnchanged) {
  const std::vector<Frame> frames = RandomFrames(2, 5);
  ShapeAccumulator accumulator(kShapes);
  Accumulate({frames[0]}, accumulator);
  const ShapeQuadratic before = accumulator.quadratic();
  Eigen::MatrixXd jtj = frames[1].J.transpose() * frames[1].J;
  jtj(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(accumulator.AddFrame(jtj, frames[1].J.transpose() * frames[1].y, 1.0));
  EXPECT_FALSE(accumulator.AddFrame(frames[1].J.transpose() * frames[1].J,
                                    frames[1].J.transpose() * frames[1].y,
                                    std::numeric_limits<double>::infinity()));
  EXPECT_EQ(accumulator.num_frames(), 1);
  EXPECT_DOUBLE_EQ(accumulator.temporal_weight(), 1.0);
  EXPECT_EQ(accumulator.quadratic().A, before.A);
  EXPECT_EQ(accumulator.quadratic().c, before.c);
}

TEST(ShapeAccumulator, ResetForgetsEveryFrame) {
  ShapeAccumulator accumulator(kShapes);
  Accumulate(RandomFrames(3, 6), accumulator);
  accumulator.Reset();
  EXPECT_EQ(accumulator.num_frames(), 0);
  EXPECT_EQ(accumulator.temporal_weight(), 0.0);
  EXPECT_EQ(accumulator.quadratic().A.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(accumulator.quadratic().c, 0.0);
}

TEST(ShapeAccumulator, TemporalDecayOutsideTheUnitIntervalIsAnInputError) {
  for (double gamma : {0.0, -0.5, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_THROW(ShapeAccumulator(kShapes, {.temporal_decay = gamma}), InputError) << gamma;
  }
}

}  // namespace
}  // namespace bodies
