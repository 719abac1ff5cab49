#include "energy/pose_prior.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>

#include <filesystem>
#include <fstream>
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
  options.rings = 5;
  options.segments = 6;
  return MakeCylinderModel(options);
}

// Poses of the branched cylinder (9 joint angles) drawn from a known 3-mode Gaussian: standard
// deviations 0.5, 0.3, 0.1 rad along fixed orthonormal directions, plus 0.01 rad isotropic noise.
// Variances 0.25, 0.09, 0.01 and 9 x 1e-4: the first two modes explain 96.9 %, so a 0.9 prior
// keeps 2 modes and a 0.99 prior 3.
struct SyntheticPoses {
  std::vector<Eigen::VectorXd> poses;
  Eigen::MatrixXd directions;  // 9 x 3
  Eigen::VectorXd mean;
};

SyntheticPoses MakePoses(int count, std::mt19937& rng) {
  SyntheticPoses s;
  const int k = 9;
  Eigen::MatrixXd random(k, 3);
  std::normal_distribution<double> normal(0, 1);
  for (int i = 0; i < random.size(); ++i) random.data()[i] = normal(rng);
  s.directions = Eigen::HouseholderQR<Eigen::MatrixXd>(random).householderQ() *
                 Eigen::MatrixXd::Identity(k, 3);
  s.mean = Eigen::VectorXd::LinSpaced(k, -0.2, 0.3);
  const Eigen::Vector3d sigma(0.5, 0.3, 0.1);
  for (int n = 0; n < count; ++n) {
    Eigen::VectorXd pose(6 + k);
    for (int i = 0; i < 6; ++i) pose[i] = 5 * normal(rng);  // root: must be ignored
    Eigen::VectorXd angles = s.mean;
    for (int m = 0; m < 3; ++m) angles += sigma[m] * normal(rng) * s.directions.col(m);
    for (int i = 0; i < k; ++i) angles[i] += 0.01 * normal(rng);
    pose.tail(k) = angles;
    s.poses.push_back(pose);
  }
  return s;
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("bodies_pose_prior_test_" + name + "_" + std::to_string(::getpid())))
      .string();
}

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(PosePrior, TrainingRecoversTheModesAndTheirVariances) {
  std::mt19937 rng(1);
  const SyntheticPoses s = MakePoses(4000, rng);
  const PosePrior prior = PosePrior::Train(s.poses);
  ASSERT_EQ(prior.dimension(), 9);
  ASSERT_EQ(prior.num_modes(), 2);
  EXPECT_GT(prior.explained_fraction(), 0.9);
  // 4000 samples: sample variances within ~5 % (2 / sqrt(N/2) standard errors).
  EXPECT_NEAR(prior.variances()[0], 0.25, 0.25 * 0.07);
  EXPECT_NEAR(prior.variances()[1], 0.09, 0.09 * 0.07);
  EXPECT_LT((prior.mean() - s.mean).cwiseAbs().maxCoeff(), 0.03);
  // The kept modes span the two leading directions: |cos| of the principal angles near 1.
  const Eigen::MatrixXd overlap = s.directions.leftCols(2).transpose() * prior.modes();
  EXPECT_GT(Eigen::JacobiSVD<Eigen::MatrixXd>(overlap).singularValues().minCoeff(), 0.99);
  PosePriorTrainingOptions options;
  options.variance_fraction = 0.99;
  EXPECT_EQ(PosePrior::Train(s.poses, options).num_modes(), 3);
}

TEST(PosePrior, EnergiesMeasureDistanceToAndInsideTheSubspace) {
  std::mt19937 rng(2);
  const SyntheticPoses s = MakePoses(2000, rng);
  const PosePrior prior = PosePrior::Train(s.poses);
  const Eigen::MatrixXd& m = prior.modes();
  // In the subspace, 2 standard deviations along mode 0 and 1 along mode 1: E_proj 0, E_dev 5.
  const Eigen::VectorXd inside = prior.mean() + 2 * std::sqrt(prior.variances()[0]) * m.col(0) +
                                 std::sqrt(prior.variances()[1]) * m.col(1);
  EXPECT_NEAR(prior.ProjectionEnergy(inside), 0.0, 1e-20);
  EXPECT_NEAR(prior.DeviationEnergy(inside), 5.0, 1e-12);
  // 0.3 rad orthogonal to the subspace: E_proj 0.09, E_dev unchanged.
  Eigen::VectorXd off = Eigen::VectorXd::Zero(9);
  off[0] = 1;
  off -= m * (m.transpose() * off);
  off.normalize();
  EXPECT_NEAR(prior.ProjectionEnergy(inside + 0.3 * off), 0.09, 1e-12);
  EXPECT_NEAR(prior.DeviationEnergy(inside + 0.3 * off), 5.0, 1e-12);
}

TEST(PosePrior, SaveLoadRoundTrip) {
  std::mt19937 rng(3);
  PosePrior prior = PosePrior::Train(MakePoses(500, rng).poses);
  prior.bone_names = {"middle", "top", "branch"};
  const std::string path = TempPath("roundtrip.json");
  prior.Save(path);
  const PosePrior loaded = PosePrior::Load(path);
  std::filesystem::remove(path);
  EXPECT_EQ(loaded.num_modes(), prior.num_modes());
  EXPECT_EQ(loaded.training_poses(), 500);
  EXPECT_EQ(loaded.bone_names, prior.bone_names);
  EXPECT_EQ(loaded.source(), path);
  EXPECT_LT((loaded.mean() - prior.mean()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((loaded.modes() - prior.modes()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((loaded.variances() - prior.variances()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(PosePrior, LoadRejectsBadFilesNamingThem) {
  const std::string path = TempPath("bad.json");
  auto expect_error = [&](const std::string& text, const std::string& problem) {
    WriteText(path, text);
    try {
      PosePrior::Load(path);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind(path, 0), 0u) << message;
      EXPECT_NE(message.find(problem), std::string::npos) << message;
    }
  };
  const std::string head = R"({"format": "bodies-pose-prior/1", "dimension": 2, )";
  expect_error("{\"format\": ", "bad JSON");
  expect_error(R"({"format": "other"})", "not a pose prior");
  expect_error(head + R"("mean": [0], "variances": [1], "modes": [[1, 0]]})",
               "\"mean\" has 1 values");
  expect_error(head + R"("mean": [0, null], "variances": [1], "modes": [[1, 0]]})",
               "not a finite number");
  expect_error(head + R"("mean": [0, 0], "variances": [-1], "modes": [[1, 0]]})", "must be > 0");
  expect_error(head + R"("mean": [0, 0], "variances": [1], "modes": [[2, 0]]})", "not orthonormal");
  std::filesystem::remove(path);
  EXPECT_THROW(PosePrior::Load(TempPath("missing.json")), InputError);
}

// Found by fuzz/fuzz_pose_prior.cc: a number beyond the double range made nlohmann throw
// out_of_range, not parse_error, and the exception escaped ReadJsonFile (core/json_file.h).
TEST(PosePrior, LoadReportsANumberBeyondTheDoubleRangeAsBadJson) {
  const std::string path = TempPath("overflow.json");
  WriteText(path,
            R"({"format": "bodies-pose-prior/1", "dimension": 2, "mean": [1E1931001319, 0]})");
  try {
    PosePrior::Load(path);
    ADD_FAILURE() << "accepted 1E1931001319";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": bad JSON"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(PosePrior, TrainingRejectsUnusableData) {
  std::vector<Eigen::VectorXd> poses(1, Eigen::VectorXd::Zero(15));
  EXPECT_THROW(PosePrior::Train(poses), InputError);
  poses.push_back(Eigen::VectorXd::Zero(14));
  EXPECT_THROW(PosePrior::Train(poses), InputError);
  poses.back() = Eigen::VectorXd::Constant(15, std::nan(""));
  EXPECT_THROW(PosePrior::Train(poses), InputError);
}

TEST(PosePriorTerm, TrainedCostIsEquationSixAndItsLinearizationMatchesFiniteDifferences) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  std::mt19937 rng(5);
  const PosePrior prior = PosePrior::Train(MakePoses(500, rng).poses);
  PosePriorTermOptions options;
  options.projection_weight = 0.7;
  options.deviation_weight = 0.2;
  PosePriorTerm term(model, &prior, options);
  EXPECT_TRUE(term.trained());
  const Eigen::VectorXd pose = testing::RandomPose(model, rng);
  skinner.SetPose(pose);
  const Eigen::VectorXd angles = pose.tail(9);
  EXPECT_NEAR(term.Cost(skinner),
              0.7 * prior.ProjectionEnergy(angles) + 0.2 * prior.DeviationEnergy(angles), 1e-12);
  const testing::LinearizationErrors errors = testing::CheckGradient(term, skinner, pose);
  EXPECT_LT(errors.gradient, 1e-8);  // quadratic: central differences exact up to rounding
  EXPECT_LT(errors.cost, 1e-12);
}

TEST(PosePriorTerm, NeutralPriorIsTheSquaredNormOfTheJointAngles) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  PosePriorTermOptions options;
  options.neutral_weight = 0.5;
  PosePriorTerm term(model, nullptr, options);
  EXPECT_FALSE(term.trained());
  std::mt19937 rng(6);
  Eigen::VectorXd pose = testing::RandomPose(model, rng);
  skinner.SetPose(pose);
  EXPECT_NEAR(term.Cost(skinner), 0.5 * pose.tail(9).squaredNorm(), 1e-14);
  pose.head<6>().setConstant(3.0);  // the root is free
  skinner.SetPose(pose);
  EXPECT_NEAR(term.Cost(skinner), 0.5 * pose.tail(9).squaredNorm(), 1e-14);
  EXPECT_LT(testing::CheckGradient(term, skinner, pose).gradient, 1e-8);
}

TEST(PosePriorTerm, RejectsAPriorOfAnotherModel) {
  const BodyModel model = BranchedCylinder();
  std::mt19937 rng(8);
  std::vector<Eigen::VectorXd> poses;
  for (int i = 0; i < 10; ++i) poses.push_back(Eigen::VectorXd::Random(20));
  const PosePrior wrong_size = PosePrior::Train(poses);
  EXPECT_THROW(PosePriorTerm(model, &wrong_size), InputError);
  PosePrior wrong_bones = PosePrior::Train(MakePoses(50, rng).poses);
  wrong_bones.bone_names = {"a", "b", "c"};
  EXPECT_THROW(PosePriorTerm(model, &wrong_bones), InputError);
}

}  // namespace
}  // namespace bodies
