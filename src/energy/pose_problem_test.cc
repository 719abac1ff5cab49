#include "energy/pose_problem.h"

#include <gtest/gtest.h>

#include <random>

#include "energy/term_checks.h"
#include "model/primitive_models.h"
#include "testing/skinning_checks.h"

namespace bodies {
namespace {

// Elliptic (radius_z < radius_x) so that the twist of each bone about its own axis is observable
// from point-to-plane residuals; a circular cylinder's twist moves vertices only tangentially.
BodyModel EllipticBranchedCylinder() {
  CylinderModelOptions options;
  options.with_branch = true;
  options.radius_z_m = 0.06;
  options.rings = 13;
  options.segments = 16;
  return MakeCylinderModel(options);
}

// Exact data at `truth`: every landmark (full confidence) and every vertex against its own posed
// position and normal.
void SetExactData(PoseProblem& problem, Skinner& skinner, const Eigen::VectorXd& truth) {
  const BodyModel& model = skinner.model();
  skinner.SetPose(truth);
  Eigen::VectorXd landmarks;
  skinner.LandmarkJacobians(landmarks, nullptr, nullptr);
  FeatureObservations features;
  for (std::size_t j = 0; j < model.landmarks.size(); ++j) {
    features.positions_in_camera.emplace_back(landmarks.segment<3>(3 * j));
    features.confidence.push_back(1.0);
  }
  problem.features().SetObservations(model, features, Eigen::Isometry3d::Identity());
  Eigen::VectorXd positions;
  skinner.PoseVertices(positions);
  const Eigen::VectorXd normals = testing::PosedVertexNormals(skinner);
  std::vector<SurfaceCorrespondence> surface;
  for (int v = 0; v < model.num_vertices(); ++v) {
    surface.push_back({v, positions.segment<3>(3 * v), normals.segment<3>(3 * v), 1.0});
  }
  problem.surface().SetCorrespondences(surface, model, Eigen::Isometry3d::Identity());
}

// Largest distance (metres) between the bone heads and landmarks at two poses.
double JointError(Skinner& skinner, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  std::vector<int> bones(skinner.model().num_bones());
  for (std::size_t j = 0; j < bones.size(); ++j) bones[j] = static_cast<int>(j);
  Eigen::VectorXd joints_a, joints_b, landmarks_a, landmarks_b;
  skinner.SetPose(a);
  skinner.JointJacobians(bones, joints_a, nullptr, nullptr);
  skinner.LandmarkJacobians(landmarks_a, nullptr, nullptr);
  skinner.SetPose(b);
  skinner.JointJacobians(bones, joints_b, nullptr, nullptr);
  skinner.LandmarkJacobians(landmarks_b, nullptr, nullptr);
  double worst = 0;
  for (Eigen::Index j = 0; j < joints_a.size() / 3; ++j) {
    worst = std::max(worst, (joints_a.segment<3>(3 * j) - joints_b.segment<3>(3 * j)).norm());
  }
  for (Eigen::Index j = 0; j < landmarks_a.size() / 3; ++j) {
    worst = std::max(worst, (landmarks_a.segment<3>(3 * j) - landmarks_b.segment<3>(3 * j)).norm());
  }
  return worst;
}

PoseProblemOptions DataOnlyOptions() {
  PoseProblemOptions options;
  options.prior.neutral_weight = 0;  // exact data: any prior would bias the answer
  return options;
}

Eigen::VectorXd Perturb(const Eigen::VectorXd& pose, std::mt19937& rng, double translation_m,
                        double angle) {
  std::uniform_real_distribution<double> unit(-1, 1);
  Eigen::VectorXd out = pose;
  for (int i = 0; i < 3; ++i) out[i] += translation_m * unit(rng);
  for (Eigen::Index i = 3; i < out.size(); ++i) out[i] += angle * unit(rng);
  return out;
}

TEST(PoseProblem, RecoversARandomPoseFromExactLandmarksAndSurface) {
  const BodyModel model = EllipticBranchedCylinder();
  Skinner skinner(model);
  PoseProblem problem(skinner, DataOnlyOptions());
  std::mt19937 rng(17);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd truth = testing::RandomPose(model, rng, 0.6);
    SetExactData(problem, skinner, truth);
    Eigen::VectorXd pose = Perturb(truth, rng, 0.05, 0.3);
    const double start_error = JointError(skinner, pose, truth);
    const LevenbergMarquardtSummary summary = problem.Solve(pose);
    // Solve leaves the skinner at the solution.
    EXPECT_EQ((skinner.pose() - pose).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_TRUE(summary.IsConverged()) << summary.BriefReport();
    EXPECT_LT(summary.final_cost, 1e-12) << summary.BriefReport();
    EXPECT_GT(start_error, 0.02);
    EXPECT_LT(JointError(skinner, pose, truth), 1e-3) << summary.BriefReport();
    EXPECT_LT((pose - truth).cwiseAbs().maxCoeff(), 1e-4);
  }
}

TEST(PoseProblem, StaysStableAtTheEulerSingularity) {
  const BodyModel model = EllipticBranchedCylinder();
  Skinner skinner(model);
  PoseProblem problem(skinner, DataOnlyOptions());
  std::mt19937 rng(23);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd truth = testing::RandomPose(model, rng, 0.6);
    testing::PutAtEulerSingularity(model, truth);
    SetExactData(problem, skinner, truth);
    Eigen::VectorXd pose = Perturb(truth, rng, 0.03, 0.1);
    const LevenbergMarquardtSummary summary = problem.Solve(pose);
    // Rank is lost at the singularity (two Euler axes align), so the angles are not unique, but the
    // body is: no divergence, the cost falls to ~0 and the joints are recovered.
    EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
    EXPECT_TRUE(pose.allFinite());
    EXPECT_LT(summary.final_cost, 1e-10) << summary.BriefReport();
    EXPECT_LT(JointError(skinner, pose, truth), 1e-3) << summary.BriefReport();
  }
}

TEST(PoseProblem, SumsOnlyActiveTermsAndReportsEachCost) {
  const BodyModel model = EllipticBranchedCylinder();
  Skinner skinner(model);
  PoseProblemOptions options;
  options.prior.neutral_weight = 0.5;
  options.smoothness.weight = 0.25;
  PoseProblem problem(skinner, options);
  std::mt19937 rng(29);
  const Eigen::VectorXd truth = testing::RandomPose(model, rng);
  SetExactData(problem, skinner, truth);
  const Eigen::VectorXd previous = Eigen::VectorXd::Zero(model.pose_size());
  problem.smoothness().SetPreviousPose(previous);
  EXPECT_FALSE(problem.contour().active());  // no contour correspondences given
  const auto costs = problem.TermCosts(truth);
  ASSERT_EQ(costs.size(), 5u);
  double sum = 0;
  for (const auto& [name, cost] : costs) sum += cost;
  EXPECT_EQ(costs[0].first, "features");
  EXPECT_NEAR(costs[0].second, 0.0, 1e-20);
  EXPECT_NEAR(costs[1].second, 0.0, 1e-20);  // surface: exact data
  EXPECT_EQ(costs[2].second, 0.0);           // contour: inactive
  EXPECT_NEAR(costs[3].second, 0.5 * truth.tail(9).squaredNorm(), 1e-12);
  EXPECT_NEAR(costs[4].second, 0.25 * truth.tail(9).squaredNorm(), 1e-12);
  EXPECT_NEAR(problem.Cost(truth), sum, 1e-12);
  // The whole problem's linearization matches its cost, like each term's.
  NormalEquations eq(model.pose_size());
  const Eigen::VectorXd moved = Perturb(truth, rng, 0.02, 0.1);
  problem.Linearize(moved, eq);
  EXPECT_NEAR(eq.cost, problem.Cost(moved), 1e-12 * eq.cost);
  // Priors pull the solution away from the data: the cost ends between 0 and the start's.
  Eigen::VectorXd pose = moved;
  const LevenbergMarquardtSummary summary = problem.Solve(pose);
  EXPECT_TRUE(summary.IsConverged()) << summary.BriefReport();
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  EXPECT_LT(summary.final_cost, problem.Cost(truth));
}

}  // namespace
}  // namespace bodies
