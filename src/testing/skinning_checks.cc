#include "testing/skinning_checks.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "model/skinning.h"

namespace bodies::testing {
namespace {

// Central differences: truncation error ~ h^2 |x'''| / 6 (about 1e-11 m for h = 1e-5 and body
// sizes of ~1 m) and round-off ~ eps |x| / h (about 1e-11 m). Tests compare against 1e-7.
constexpr double kStep = 1e-5;

double MaxAbsDiff(const JacobianMatrix& a, const JacobianMatrix& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

template <typename Evaluate>
JacobianMatrix Numeric(int rows, int cols, const Eigen::VectorXd& x, Evaluate&& evaluate) {
  JacobianMatrix j(rows, cols);
  Eigen::VectorXd plus, minus;
  for (int c = 0; c < cols; ++c) {
    Eigen::VectorXd xp = x;
    Eigen::VectorXd xm = x;
    xp[c] += kStep;
    xm[c] -= kStep;
    evaluate(xp, plus);
    evaluate(xm, minus);
    j.col(c) = (plus - minus) / (2 * kStep);
  }
  return j;
}

}  // namespace

Eigen::VectorXd RandomPose(const BodyModel& model, std::mt19937& rng, double max_angle) {
  std::uniform_real_distribution<double> angle(-max_angle, max_angle);
  std::uniform_real_distribution<double> offset(-1.0, 1.0);
  Eigen::VectorXd pose(model.pose_size());
  for (int i = 0; i < 3; ++i) pose[i] = offset(rng);
  for (int i = 3; i < pose.size(); ++i) pose[i] = angle(rng);
  return pose;
}

Eigen::VectorXd RandomShape(const BodyModel& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> weight(0.0, 1.0);
  Eigen::VectorXd shape(model.num_shapes());
  for (int i = 0; i < shape.size(); ++i) shape[i] = weight(rng);
  return shape;
}

void PutAtEulerSingularity(const BodyModel& model, Eigen::VectorXd& pose) {
  const double near = M_PI / 2 - 1e-5;
  pose[4] = near;
  for (std::size_t m = 0; m < model.tracked_bones.size(); ++m) {
    pose[6 + 3 * m + 1] = (m % 2 == 0) ? near : -near;
  }
}

std::vector<int> SampleVertices(const BodyModel& model, std::mt19937& rng, double fraction) {
  std::bernoulli_distribution keep(fraction);
  std::vector<int> out;
  for (int i = 0; i < model.num_vertices(); ++i) {
    if (keep(rng)) out.push_back(i);
  }
  if (out.empty()) out.push_back(model.num_vertices() / 2);
  return out;
}

JacobianErrors CompareJacobians(const BodyModel& model, const Eigen::VectorXd& pose,
                                const Eigen::VectorXd& shape, const std::vector<int>& vertices) {
  JacobianErrors e;
  Skinner skinner(model);
  skinner.SetShape(shape);
  skinner.SetPose(pose);
  std::vector<int> bones(model.num_bones());
  for (int j = 0; j < model.num_bones(); ++j) bones[j] = j;

  Eigen::VectorXd positions;
  JacobianMatrix d_pose, d_shape;
  const int nv = static_cast<int>(vertices.size());

  // Positions agree with the plain posing path.
  skinner.VertexJacobians(vertices, positions, &d_pose, &d_shape);
  Eigen::VectorXd all;
  skinner.PoseVertices(all);
  for (int i = 0; i < nv; ++i) {
    e.position = std::max(
        e.position,
        (all.segment<3>(3 * vertices[i]) - positions.segment<3>(3 * i)).cwiseAbs().maxCoeff());
  }

  Skinner probe(model);
  auto vertices_at_pose = [&](const Eigen::VectorXd& p, Eigen::VectorXd& out) {
    probe.SetShape(shape);
    probe.SetPose(p);
    probe.VertexJacobians(vertices, out, nullptr, nullptr);
  };
  auto vertices_at_shape = [&](const Eigen::VectorXd& s, Eigen::VectorXd& out) {
    probe.SetShape(s);
    probe.SetPose(pose);
    probe.VertexJacobians(vertices, out, nullptr, nullptr);
  };
  e.vertex_pose = MaxAbsDiff(d_pose, Numeric(3 * nv, model.pose_size(), pose, vertices_at_pose));
  if (model.num_shapes() > 0) {
    e.vertex_shape =
        MaxAbsDiff(d_shape, Numeric(3 * nv, model.num_shapes(), shape, vertices_at_shape));
  }

  skinner.JointJacobians(bones, positions, &d_pose, &d_shape);
  auto joints_at_pose = [&](const Eigen::VectorXd& p, Eigen::VectorXd& out) {
    probe.SetShape(shape);
    probe.SetPose(p);
    probe.JointJacobians(bones, out, nullptr, nullptr);
  };
  auto joints_at_shape = [&](const Eigen::VectorXd& s, Eigen::VectorXd& out) {
    probe.SetShape(s);
    probe.SetPose(pose);
    probe.JointJacobians(bones, out, nullptr, nullptr);
  };
  const int nb = model.num_bones();
  e.joint_pose = MaxAbsDiff(d_pose, Numeric(3 * nb, model.pose_size(), pose, joints_at_pose));
  if (model.num_shapes() > 0) {
    e.joint_shape =
        MaxAbsDiff(d_shape, Numeric(3 * nb, model.num_shapes(), shape, joints_at_shape));
  }

  if (!model.landmarks.empty()) {
    const int nl = static_cast<int>(model.landmarks.size());
    skinner.LandmarkJacobians(positions, &d_pose, &d_shape);
    auto landmarks_at_pose = [&](const Eigen::VectorXd& p, Eigen::VectorXd& out) {
      probe.SetShape(shape);
      probe.SetPose(p);
      probe.LandmarkJacobians(out, nullptr, nullptr);
    };
    auto landmarks_at_shape = [&](const Eigen::VectorXd& s, Eigen::VectorXd& out) {
      probe.SetShape(s);
      probe.SetPose(pose);
      probe.LandmarkJacobians(out, nullptr, nullptr);
    };
    e.landmark_pose =
        MaxAbsDiff(d_pose, Numeric(3 * nl, model.pose_size(), pose, landmarks_at_pose));
    if (model.num_shapes() > 0) {
      e.landmark_shape =
          MaxAbsDiff(d_shape, Numeric(3 * nl, model.num_shapes(), shape, landmarks_at_shape));
    }
  }
  return e;
}

void ExpectJacobianErrorsBelow(const JacobianErrors& e, double tolerance) {
  EXPECT_LT(e.position, 1e-12);
  EXPECT_LT(e.vertex_pose, tolerance);
  EXPECT_LT(e.vertex_shape, tolerance);
  EXPECT_LT(e.joint_pose, tolerance);
  EXPECT_LT(e.joint_shape, tolerance);
  EXPECT_LT(e.landmark_pose, tolerance);
  EXPECT_LT(e.landmark_shape, tolerance);
}

}  // namespace bodies::testing
