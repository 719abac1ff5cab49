#pragma once

// One property suite for every body model (Sophus-style): the analytic Jacobians of Skinner are
// compared with central finite differences at random poses and shapes, including angles next to
// the Euler singularity. Used by the tests of each model (primitive, MakeHuman, default).

#include <Eigen/Core>
#include <random>
#include <vector>

#include "model/body_model.h"

namespace bodies::testing {

// A random pose: translation within 1 m, every angle uniform in [-max_angle, max_angle].
Eigen::VectorXd RandomPose(const BodyModel& model, std::mt19937& rng, double max_angle = 0.8);
// A random shape, each weight uniform in [0, 1].
Eigen::VectorXd RandomShape(const BodyModel& model, std::mt19937& rng);
// Sets the middle Euler angle of the root (pitch) and of every tracked bone to +-(pi/2 - 1e-5).
void PutAtEulerSingularity(const BodyModel& model, Eigen::VectorXd& pose);

// Largest |analytic - numeric| over all entries (metres per radian, metres per metre, or metres
// per unit weight) of vertex, joint and landmark Jacobians w.r.t. pose and shape.
struct JacobianErrors {
  double vertex_pose = 0;
  double vertex_shape = 0;
  double joint_pose = 0;
  double joint_shape = 0;
  double landmark_pose = 0;
  double landmark_shape = 0;
  double position = 0;  // positions from VertexJacobians vs PoseVertices
};
JacobianErrors CompareJacobians(const BodyModel& model, const Eigen::VectorXd& pose,
                                const Eigen::VectorXd& shape, const std::vector<int>& vertices);

// EXPECTs every error of `e` below `tolerance` (and positions to agree to 1e-12 m).
void ExpectJacobianErrorsBelow(const JacobianErrors& e, double tolerance);

// Every vertex index in [0, V) with probability `fraction` (seeded), at least one.
std::vector<int> SampleVertices(const BodyModel& model, std::mt19937& rng, double fraction);

}  // namespace bodies::testing
