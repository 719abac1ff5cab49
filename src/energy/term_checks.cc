#include "energy/term_checks.h"

#include <algorithm>
#include <cmath>

namespace bodies::testing {
namespace {

// Central-difference steps: the gradient's truncation error is O(h^2) and its rounding
// O(eps E / h); 1e-6 balances them for costs of order 1. The second difference needs a larger
// step (rounding O(eps E / h^2)); at a zero-residual point E itself is O(h^2), so 1e-4 suffices.
constexpr double kGradientStep = 1e-6;
constexpr double kCurvatureStep = 1e-4;

}  // namespace

LinearizationErrors CheckGradient(PoseTerm& term, Skinner& skinner, const Eigen::VectorXd& pose) {
  const int p = static_cast<int>(pose.size());
  NormalEquations eq(p);
  skinner.SetPose(pose);
  term.Linearize(skinner, eq);
  const double cost = term.Cost(skinner);
  Eigen::VectorXd numeric(p);
  Eigen::VectorXd x = pose;
  for (int i = 0; i < p; ++i) {
    x[i] = pose[i] + kGradientStep;
    skinner.SetPose(x);
    const double plus = term.Cost(skinner);
    x[i] = pose[i] - kGradientStep;
    skinner.SetPose(x);
    const double minus = term.Cost(skinner);
    x[i] = pose[i];
    numeric[i] = (plus - minus) / (2 * kGradientStep);
  }
  LinearizationErrors errors;
  errors.gradient =
      (2 * eq.Jtr - numeric).cwiseAbs().maxCoeff() / std::max(1.0, numeric.cwiseAbs().maxCoeff());
  errors.cost = std::abs(eq.cost - cost) / std::max(1.0, cost);
  return errors;
}

double CheckGaussNewtonMatrix(PoseTerm& term, Skinner& skinner, const Eigen::VectorXd& pose,
                              std::mt19937& rng, int directions) {
  const int p = static_cast<int>(pose.size());
  NormalEquations eq(p);
  skinner.SetPose(pose);
  term.Linearize(skinner, eq);
  std::normal_distribution<double> normal(0, 1);
  double worst = 0;
  for (int k = 0; k < directions; ++k) {
    Eigen::VectorXd d(p);
    for (int i = 0; i < p; ++i) d[i] = normal(rng);
    d.normalize();
    skinner.SetPose(pose + kCurvatureStep * d);
    const double plus = term.Cost(skinner);
    skinner.SetPose(pose - kCurvatureStep * d);
    const double minus = term.Cost(skinner);
    const double numeric = (plus + minus) / (2 * kCurvatureStep * kCurvatureStep);
    const double analytic = d.dot(eq.JtJ * d);
    worst = std::max(worst, std::abs(numeric - analytic) / std::max(1e-12, std::abs(analytic)));
  }
  skinner.SetPose(pose);
  return worst;
}

Eigen::VectorXd PosedVertexNormals(const Skinner& skinner) {
  Eigen::VectorXd positions;
  skinner.PoseVertices(positions);
  Eigen::VectorXd normals = Eigen::VectorXd::Zero(positions.size());
  for (const Eigen::Vector3i& t : skinner.model().triangles) {
    const Eigen::Vector3d a = positions.segment<3>(3 * t[0]);
    const Eigen::Vector3d b = positions.segment<3>(3 * t[1]);
    const Eigen::Vector3d c = positions.segment<3>(3 * t[2]);
    const Eigen::Vector3d n = (b - a).cross(c - a);  // twice the area times the unit normal
    for (int corner = 0; corner < 3; ++corner) normals.segment<3>(3 * t[corner]) += n;
  }
  for (Eigen::Index i = 0; i < normals.size() / 3; ++i) normals.segment<3>(3 * i).normalize();
  return normals;
}

}  // namespace bodies::testing
