#include "energy/smoothness_term.h"

#include <gtest/gtest.h>

#include <random>

#include "energy/term_checks.h"
#include "model/primitive_models.h"
#include "testing/skinning_checks.h"

namespace bodies {
namespace {

BodyModel BranchedCylinder() {
  CylinderModelOptions options;
  options.with_branch = true;
  options.rings = 5;
  options.segments = 6;
  return MakeCylinderModel(options);
}

TEST(SmoothnessTerm, PenalisesJointAngleChangesOnlyByDefault) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  Eigen::VectorXd previous = Eigen::VectorXd::Zero(model.pose_size());
  SmoothnessTermOptions options;
  options.weight = 2.0;
  SmoothnessTerm term(options);
  EXPECT_FALSE(term.active());
  term.SetPreviousPose(previous);
  EXPECT_TRUE(term.active());
  Eigen::VectorXd pose = previous;
  pose.head<6>().setConstant(0.5);  // root: ignored
  pose[6] = 0.1;
  pose[10] = -0.2;
  skinner.SetPose(pose);
  EXPECT_NEAR(term.Cost(skinner), 2.0 * (0.01 + 0.04), 1e-15);
  options.include_root = true;
  SmoothnessTerm with_root(options);
  with_root.SetPreviousPose(previous);
  EXPECT_NEAR(with_root.Cost(skinner), 2.0 * (6 * 0.25 + 0.01 + 0.04), 1e-14);
}

TEST(SmoothnessTerm, AColumnScaleMultipliesTheWeightOfThatColumnUntilCleared) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  SmoothnessTermOptions options;
  options.weight = 2.0;
  SmoothnessTerm term(options);
  const Eigen::VectorXd previous = Eigen::VectorXd::Zero(model.pose_size());
  term.SetPreviousPose(previous);
  Eigen::VectorXd pose = previous;
  pose[6] = 0.1;
  pose[10] = -0.2;
  skinner.SetPose(pose);
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(model.pose_size());
  scale[10] = 30.0;
  term.SetColumnScale(scale);
  EXPECT_NEAR(term.Cost(skinner), 2.0 * (0.01 + 30.0 * 0.04), 1e-14);
  term.ClearColumnScale();
  EXPECT_NEAR(term.Cost(skinner), 2.0 * (0.01 + 0.04), 1e-15);
}

TEST(SmoothnessTerm, LinearizationMatchesFiniteDifferencesOfItsCost) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  std::mt19937 rng(4);
  for (const bool include_root : {false, true}) {
    SmoothnessTermOptions options;
    options.include_root = include_root;
    SmoothnessTerm term(options);
    term.SetPreviousPose(testing::RandomPose(model, rng));
    const Eigen::VectorXd pose = testing::RandomPose(model, rng);
    for (const bool scaled : {false, true}) {
      if (scaled) {
        std::uniform_real_distribution<double> uniform(0.0, 50.0);
        Eigen::VectorXd scale(model.pose_size());
        for (Eigen::Index c = 0; c < scale.size(); ++c) scale[c] = uniform(rng);
        term.SetColumnScale(scale);
      }
      const testing::LinearizationErrors errors = testing::CheckGradient(term, skinner, pose);
      EXPECT_LT(errors.gradient, 1e-8);  // quadratic: central differences are exact up to rounding
      EXPECT_LT(errors.cost, 1e-14);
    }
  }
}

}  // namespace
}  // namespace bodies
