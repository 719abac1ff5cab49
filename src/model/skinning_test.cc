#include "model/skinning.h"

#include <gtest/gtest.h>

#include <random>

#include "model/primitive_models.h"
#include "testing/skinning_checks.h"

namespace bodies {
namespace {

BodyModel BranchedCylinder() {
  CylinderModelOptions o;
  o.with_branch = true;
  o.rings = 13;
  o.segments = 12;
  return MakeCylinderModel(o);
}

TEST(Skinning, ZeroPoseReturnsRestMeshExactly) {
  const BodyModel model = BranchedCylinder();
  std::mt19937 rng(1);
  Skinner skinner(model);
  skinner.SetShape(testing::RandomShape(model, rng));
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  // Exactly: the zero pose builds identity rotations and zero offsets, and weights sum to 1 up to
  // rounding, so the only error is the weighted sum itself (a few ulp).
  EXPECT_LT((posed - skinner.rest_vertices()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Skinning, RotatingOneBoneMovesOnlyTheVerticesItWeights) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  const int branch = model.skeleton.Find("branch");
  ASSERT_GE(branch, 0);
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(model.pose_size());
  const int column = 6 + 3 * 2;  // tracked bones are middle, top, branch
  ASSERT_EQ(model.tracked_bones[2], branch);
  pose[column + 2] = 0.7;
  skinner.SetPose(pose);
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  int moved = 0;
  for (int i = 0; i < model.num_vertices(); ++i) {
    bool weighted = false;
    for (int k = model.weight_offset[i]; k < model.weight_offset[i + 1]; ++k) {
      weighted |= model.weight_bone[k] == branch;
    }
    const double displacement =
        (posed.segment<3>(3 * i) - skinner.rest_vertices().segment<3>(3 * i)).norm();
    if (weighted) {
      moved += displacement > 1e-6 ? 1 : 0;
    } else {
      EXPECT_EQ(displacement, 0.0) << "vertex " << i;
    }
  }
  EXPECT_GT(moved, 100);
}

TEST(Skinning, RootTranslationAndYawMoveTheWholeBodyRigidly) {
  const BodyModel model = MakeCylinderModel();
  Skinner skinner(model);
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(model.pose_size());
  pose.head<3>() = Eigen::Vector3d(0.1, -0.2, 2.0);
  pose[3] = M_PI / 2;  // yaw 90 degrees about +Y
  skinner.SetPose(pose);
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  // A point at +X on the rest cylinder goes to -Z (rotation about +Y by 90 degrees), then shifts.
  const Eigen::Vector3d rest = skinner.rest_vertices().segment<3>(3 * 100);
  const Eigen::Vector3d expected = Eigen::Vector3d(rest.z(), rest.y(), -rest.x()) + pose.head<3>();
  EXPECT_LT((posed.segment<3>(3 * 100) - expected).norm(), 1e-12);
}

TEST(Skinning, JointsFollowShapeChanges) {
  const BodyModel model = MakeCylinderModel();
  Skinner skinner(model);
  const double top_rest = skinner.rest_joints()[3 * 2 + 1];
  Eigen::VectorXd shape = Eigen::VectorXd::Zero(2);
  shape[1] = 1.0;  // length-incr
  skinner.SetShape(shape);
  EXPECT_NEAR(skinner.rest_joints()[3 * 2 + 1], top_rest * 1.3, 1e-12);
  EXPECT_NEAR(skinner.joint_position(2).y(), top_rest * 1.3, 1e-12);
}

// Tolerance 1e-7: central differences are accurate to ~1e-10 here (see skinning_checks.cc); a
// wrong term (a missing chain link, a wrong axis) produces errors of order 0.01-1.
constexpr double kJacobianTolerance = 1e-7;

void ExpectJacobiansMatch(const BodyModel& model, const Eigen::VectorXd& pose,
                          const Eigen::VectorXd& shape) {
  std::vector<int> vertices(model.num_vertices());
  for (int i = 0; i < model.num_vertices(); ++i) vertices[i] = i;
  testing::ExpectJacobianErrorsBelow(testing::CompareJacobians(model, pose, shape, vertices),
                                     kJacobianTolerance);
}

TEST(Skinning, JacobiansMatchFiniteDifferencesAtRandomPosesAndShapes) {
  const BodyModel model = BranchedCylinder();
  std::mt19937 rng(42);
  for (int trial = 0; trial < 5; ++trial) {
    ExpectJacobiansMatch(model, testing::RandomPose(model, rng, 1.5),
                         testing::RandomShape(model, rng));
  }
}

TEST(Skinning, JacobiansMatchFiniteDifferencesNearEulerSingularity) {
  const BodyModel model = BranchedCylinder();
  std::mt19937 rng(43);
  Eigen::VectorXd pose = testing::RandomPose(model, rng);
  testing::PutAtEulerSingularity(model, pose);
  ExpectJacobiansMatch(model, pose, testing::RandomShape(model, rng));
}

}  // namespace
}  // namespace bodies
