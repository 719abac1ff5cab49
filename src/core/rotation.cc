#include "core/rotation.h"

#include <algorithm>
#include <cmath>

namespace bodies {

std::array<int, 3> EulerAxisIndices(EulerOrder order) {
  switch (order) {
    case EulerOrder::kXYZ:
      return {0, 1, 2};
    case EulerOrder::kYXZ:
      return {1, 0, 2};
  }
  return {0, 1, 2};
}

Eigen::Matrix3d ElementaryRotation(int axis, double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  Eigen::Matrix3d r;
  switch (axis) {
    case 0:
      r << 1, 0, 0, 0, c, -s, 0, s, c;
      break;
    case 1:
      r << c, 0, s, 0, 1, 0, -s, 0, c;
      break;
    default:
      r << c, -s, 0, s, c, 0, 0, 0, 1;
      break;
  }
  return r;
}

Eigen::Matrix3d EulerToMatrix(EulerOrder order, const Eigen::Vector3d& angles) {
  const auto axes = EulerAxisIndices(order);
  return ElementaryRotation(axes[0], angles[0]) * ElementaryRotation(axes[1], angles[1]) *
         ElementaryRotation(axes[2], angles[2]);
}

Eigen::Matrix3d EulerAxes(EulerOrder order, const Eigen::Vector3d& angles) {
  const auto axes = EulerAxisIndices(order);
  const Eigen::Matrix3d r0 = ElementaryRotation(axes[0], angles[0]);
  const Eigen::Matrix3d r01 = r0 * ElementaryRotation(axes[1], angles[1]);
  Eigen::Matrix3d out;
  out.col(0) = Eigen::Vector3d::Unit(axes[0]);
  out.col(1) = r0.col(axes[1]);
  out.col(2) = r01.col(axes[2]);
  return out;
}

Eigen::Vector3d MatrixToEuler(EulerOrder order, const Eigen::Matrix3d& r) {
  Eigen::Vector3d a;
  switch (order) {
    case EulerOrder::kXYZ:
      // R = Rx Ry Rz: r02 = sin(b), r12 = -sin(a)cos(b), r22 = cos(a)cos(b),
      // r01 = -cos(b)sin(c), r00 = cos(b)cos(c).
      a[1] = std::asin(std::clamp(r(0, 2), -1.0, 1.0));
      a[0] = std::atan2(-r(1, 2), r(2, 2));
      a[2] = std::atan2(-r(0, 1), r(0, 0));
      break;
    case EulerOrder::kYXZ:
      // R = Ry Rx Rz: r12 = -sin(b), r02 = sin(a)cos(b), r22 = cos(a)cos(b),
      // r10 = cos(b)sin(c), r11 = cos(b)cos(c).
      a[1] = std::asin(std::clamp(-r(1, 2), -1.0, 1.0));
      a[0] = std::atan2(r(0, 2), r(2, 2));
      a[2] = std::atan2(r(1, 0), r(1, 1));
      break;
  }
  return a;
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

}  // namespace bodies
