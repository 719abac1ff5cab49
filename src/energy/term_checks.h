#pragma once

// Test support for the energy terms (compiled into energy_test only): a Sophus-style property
// check of a term's analytic linearization against finite differences of its own Cost().
//   - gradient: 2 Jtr must equal dE/dx (central differences), at a pose where residuals are
//     non-zero;
//   - Gauss-Newton matrix: where every residual is zero, E(x + h d) = h^2 d^T JtJ d + O(h^3), so
//     (E(x + h d) + E(x - h d)) / (2 h^2) checks JtJ along random directions d.

#include <random>

#include "energy/pose_term.h"

namespace bodies::testing {

struct LinearizationErrors {
  double gradient = 0;  // max |2 Jtr - dE/dx| / max(1, max |dE/dx|)
  double cost = 0;      // |Linearize cost - Cost()| / max(1, Cost())
};

// Poses skinner at pose, then compares (restores nothing).
LinearizationErrors CheckGradient(PoseTerm& term, Skinner& skinner, const Eigen::VectorXd& pose);

// Largest relative error of d^T JtJ d against the second difference of Cost() over `directions`
// random unit directions; call where the term's residuals vanish at pose.
double CheckGaussNewtonMatrix(PoseTerm& term, Skinner& skinner, const Eigen::VectorXd& pose,
                              std::mt19937& rng, int directions = 8);

// Area-weighted vertex normals of the skinner's posed mesh (model frame), 3V.
Eigen::VectorXd PosedVertexNormals(const Skinner& skinner);

}  // namespace bodies::testing
