#include "core/rotation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace bodies {
namespace {

// Each axis is checked against the numerical derivative of R: dR/da_i R^T must equal [axis_i]x.
// Central differences with h = 1e-6 are accurate to ~1e-10 on unit-scale rotations.
void ExpectAxesMatchNumeric(EulerOrder order, const Eigen::Vector3d& angles) {
  const Eigen::Matrix3d r = EulerToMatrix(order, angles);
  const Eigen::Matrix3d axes = EulerAxes(order, angles);
  const double h = 1e-6;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d plus = angles, minus = angles;
    plus[i] += h;
    minus[i] -= h;
    const Eigen::Matrix3d d = (EulerToMatrix(order, plus) - EulerToMatrix(order, minus)) / (2 * h);
    EXPECT_LT((d * r.transpose() - Skew(axes.col(i))).cwiseAbs().maxCoeff(), 1e-8)
        << "angle " << i << " at " << angles.transpose();
  }
}

TEST(Rotation, EulerXyzComposesElementaryRotationsInOrder) {
  const Eigen::Vector3d a(0.3, -0.7, 1.1);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitX()) *
                                    Eigen::AngleAxisd(a[1], Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(a[2], Eigen::Vector3d::UnitZ()))
                                       .toRotationMatrix();
  EXPECT_LT((EulerToMatrix(EulerOrder::kXYZ, a) - expected).cwiseAbs().maxCoeff(), 1e-15);
  const Eigen::Matrix3d yxz = (Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(a[1], Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(a[2], Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix();
  EXPECT_LT((EulerToMatrix(EulerOrder::kYXZ, a) - yxz).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Rotation, AxesAreDerivativesAtRandomAndSingularAngles) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (const EulerOrder order : {EulerOrder::kXYZ, EulerOrder::kYXZ}) {
    for (int trial = 0; trial < 50; ++trial)
      ExpectAxesMatchNumeric(order, {u(rng), u(rng), u(rng)});
    for (const double middle : {M_PI / 2, M_PI / 2 - 1e-5, -M_PI / 2 + 1e-5, 0.0, 1e-5, M_PI}) {
      ExpectAxesMatchNumeric(order, {0.4, middle, -1.2});
    }
  }
}

TEST(Rotation, MatrixToEulerInvertsAwayFromSingularity) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> outer(-M_PI + 1e-3, M_PI - 1e-3);
  std::uniform_real_distribution<double> middle(-M_PI / 2 + 1e-3, M_PI / 2 - 1e-3);
  for (const EulerOrder order : {EulerOrder::kXYZ, EulerOrder::kYXZ}) {
    for (int trial = 0; trial < 100; ++trial) {
      const Eigen::Vector3d a(outer(rng), middle(rng), outer(rng));
      EXPECT_LT((MatrixToEuler(order, EulerToMatrix(order, a)) - a).cwiseAbs().maxCoeff(), 1e-9);
    }
  }
}

TEST(Rotation, MatrixToEulerReproducesRotationAtSingularity) {
  for (const EulerOrder order : {EulerOrder::kXYZ, EulerOrder::kYXZ}) {
    const Eigen::Matrix3d r = EulerToMatrix(order, {0.3, M_PI / 2, 0.2});
    EXPECT_LT((EulerToMatrix(order, MatrixToEuler(order, r)) - r).cwiseAbs().maxCoeff(), 1e-7);
  }
}

}  // namespace
}  // namespace bodies
