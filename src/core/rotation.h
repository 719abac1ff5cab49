#pragma once

// Euler-angle rotations and their derivatives.
//
// A rotation is R = R_a(angles[0]) * R_b(angles[1]) * R_c(angles[2]) for the axis order (a, b, c),
// the convention of the paper's §2.1 (R^x R^y R^z for bones). Derivatives are expressed as the
// "world" axes of the three elementary rotations, which is what posing Jacobians need:
//   dR/dangle_i = [axis_i]x R,  axis_0 = u_a, axis_1 = R_a u_b, axis_2 = R_a R_b u_c.
// These axes are smooth everywhere; at the Euler singularity (middle angle = ±pi/2) axis_0 and
// axis_2 become parallel, so the parametrisation loses rank there but its derivatives stay exact.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace bodies {

enum class EulerOrder {
  kXYZ,  // bones (paper §2.1)
  kYXZ,  // the root: yaw first, so that turning in place (about +Y, up) never meets the
         // singularity, which then sits at pitch ±90° (lying down) instead.
};

Eigen::Matrix3d ElementaryRotation(int axis, double angle);  // axis 0 = x, 1 = y, 2 = z

Eigen::Matrix3d EulerToMatrix(EulerOrder order, const Eigen::Vector3d& angles);

// Columns are the rotation axes of the three angles, in the frame the rotation maps into.
Eigen::Matrix3d EulerAxes(EulerOrder order, const Eigen::Vector3d& angles);

// Recovers angles with EulerToMatrix(order, angles) == rotation (middle angle in [-pi/2, pi/2]).
Eigen::Vector3d MatrixToEuler(EulerOrder order, const Eigen::Matrix3d& rotation);

std::array<int, 3> EulerAxisIndices(EulerOrder order);

Eigen::Matrix3d Skew(const Eigen::Vector3d& v);

}  // namespace bodies
