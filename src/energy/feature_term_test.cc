#include "energy/feature_term.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "energy/term_checks.h"
#include "model/primitive_models.h"
#include "testing/skinning_checks.h"

namespace bodies {
namespace {

BodyModel BranchedCylinder() {
  CylinderModelOptions options;
  options.with_branch = true;
  options.rings = 9;
  options.segments = 12;
  return MakeCylinderModel(options);
}

// Observations at the posed landmarks plus `offset`, one missing and one at half confidence.
FeatureObservations Observe(const Skinner& skinner, double offset) {
  Eigen::VectorXd positions;
  skinner.LandmarkJacobians(positions, nullptr, nullptr);
  const int n = static_cast<int>(positions.size() / 3);
  FeatureObservations obs;
  for (int j = 0; j < n; ++j) {
    obs.positions_in_camera.emplace_back(positions.segment<3>(3 * j) +
                                         Eigen::Vector3d::Constant(offset * (j + 1)));
    obs.confidence.push_back(j == 1 ? 0.5 : 1.0);
  }
  obs.positions_in_camera[2].reset();
  return obs;
}

TEST(FeatureTerm, LinearizationMatchesFiniteDifferencesOfItsCost) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd pose = testing::RandomPose(model, rng);
    skinner.SetPose(pose);
    FeatureTerm term;
    term.SetObservations(model, Observe(skinner, 0.03), Eigen::Isometry3d::Identity());
    const testing::LinearizationErrors errors = testing::CheckGradient(term, skinner, pose);
    // Central differences with h = 1e-6 on a cost of order 1e-2: errors ~1e-9.
    EXPECT_LT(errors.gradient, 1e-7);
    EXPECT_LT(errors.cost, 1e-12);
    skinner.SetPose(pose);
    term.SetObservations(model, Observe(skinner, 0.0), Eigen::Isometry3d::Identity());
    EXPECT_LT(testing::CheckGaussNewtonMatrix(term, skinner, pose, rng), 1e-4);
  }
}

TEST(FeatureTerm, CostWeighsByConfidenceAndSkipsMissingFeatures) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  FeatureTermOptions options;
  options.weight = 2.0;
  FeatureTerm term(options);
  const double offset = 0.01;
  term.SetObservations(model, Observe(skinner, offset), Eigen::Isometry3d::Identity());
  EXPECT_EQ(term.num_present(), 3);
  // Landmark j is off by offset (j + 1) on each axis: 3 (offset (j + 1))^2, j = 0, 1 (c = 0.5), 3.
  const double expected = 2.0 * 3 * offset * offset * (1 + 0.5 * 4 + 16);
  EXPECT_NEAR(term.Cost(skinner), expected, 1e-15);
}

TEST(FeatureTerm, TargetsInTheCameraFrameGiveTheSameCost) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  std::mt19937 rng(3);
  skinner.SetPose(testing::RandomPose(model, rng));
  const FeatureObservations in_model = Observe(skinner, 0.02);
  Eigen::Isometry3d camera_from_model = Eigen::Isometry3d::Identity();
  camera_from_model.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  camera_from_model.translation() = Eigen::Vector3d(0.1, 0.8, 3.0);
  FeatureObservations in_camera = in_model;
  for (auto& p : in_camera.positions_in_camera) {
    if (p) p = camera_from_model * *p;
  }
  FeatureTerm a;
  FeatureTerm b;
  a.SetObservations(model, in_model, Eigen::Isometry3d::Identity());
  b.SetObservations(model, in_camera, camera_from_model);
  EXPECT_NEAR(a.Cost(skinner), b.Cost(skinner), 1e-14);
  EXPECT_GT(a.Cost(skinner), 1e-4);
}

TEST(FeatureTerm, NonFiniteObservationsCountAsMissing) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  FeatureObservations obs = Observe(skinner, 0.0);
  obs.positions_in_camera[0] = Eigen::Vector3d(std::nan(""), 0, 0);
  obs.confidence[1] = std::nan("");
  FeatureTerm term;
  term.SetObservations(model, obs, Eigen::Isometry3d::Identity());
  EXPECT_EQ(term.num_present(), 1);
  EXPECT_TRUE(std::isfinite(term.Cost(skinner)));
}

TEST(FeatureWeightSchedule, StartsStrongAndDecaysToZero) {
  const FeatureWeightSchedule schedule;
  EXPECT_DOUBLE_EQ(schedule.WeightAt(0), 100.0);
  EXPECT_DOUBLE_EQ(schedule.WeightAt(1), 10.0);
  EXPECT_NEAR(schedule.WeightAt(3), 0.1, 1e-12);
  EXPECT_EQ(schedule.WeightAt(4), 0.0);
  EXPECT_EQ(schedule.WeightAt(40), 0.0);
  FeatureWeightSchedule bad;
  bad.decay = 1.5;
  EXPECT_THROW(bad.Check(), InputError);
}

}  // namespace
}  // namespace bodies
