#include "energy/surface_term.h"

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
  options.rings = 9;
  options.segments = 12;
  return MakeCylinderModel(options);
}

// Correspondences for every `stride`-th vertex: target = posed vertex + offset along its normal
// plus a tangential slide (which point-to-plane ignores to first order).
std::vector<SurfaceCorrespondence> Correspond(const Skinner& skinner, double offset, int stride) {
  Eigen::VectorXd positions;
  skinner.PoseVertices(positions);
  const Eigen::VectorXd normals = testing::PosedVertexNormals(skinner);
  std::vector<SurfaceCorrespondence> out;
  for (int v = 0; v < skinner.model().num_vertices(); v += stride) {
    const Eigen::Vector3d n = normals.segment<3>(3 * v);
    out.push_back({v, positions.segment<3>(3 * v) + offset * n, n, v % 3 == 0 ? 0.5 : 1.0});
  }
  return out;
}

TEST(SurfaceTerm, LinearizationMatchesFiniteDifferencesOfItsCost) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd pose = testing::RandomPose(model, rng);
    skinner.SetPose(pose);
    SurfaceTerm term;
    term.SetCorrespondences(Correspond(skinner, 0.02, 3), model, Eigen::Isometry3d::Identity());
    // Move the pose away, so that residuals are not all equal to the offset.
    const Eigen::VectorXd moved = pose + 0.05 * Eigen::VectorXd::Ones(pose.size());
    const testing::LinearizationErrors errors = testing::CheckGradient(term, skinner, moved);
    EXPECT_LT(errors.gradient, 1e-7);  // h = 1e-6 central differences: ~1e-9 observed
    EXPECT_LT(errors.cost, 1e-12);
    skinner.SetPose(pose);
    term.SetCorrespondences(Correspond(skinner, 0.0, 3), model, Eigen::Isometry3d::Identity());
    EXPECT_LT(testing::CheckGaussNewtonMatrix(term, skinner, pose, rng), 1e-4);
  }
}

TEST(SurfaceTerm, CostIsTheWeightedPointToPlaneDistance) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  const double offset = 0.004;
  std::vector<SurfaceCorrespondence> c = Correspond(skinner, offset, 5);
  double expected = 0;
  for (const auto& k : c) expected += k.weight * offset * offset;
  // A camera frame changes nothing: the distance is invariant under a rigid map.
  Eigen::Isometry3d camera_from_model(
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  camera_from_model.translation() = Eigen::Vector3d(0.3, -0.2, 2.5);
  for (auto& k : c) {
    k.point_in_camera = camera_from_model * k.point_in_camera;
    k.normal_in_camera = camera_from_model.linear() * k.normal_in_camera;
  }
  SurfaceTermOptions options;
  options.weight = 3.0;
  SurfaceTerm term(options);
  term.SetCorrespondences(c, model, camera_from_model);
  EXPECT_NEAR(term.Cost(skinner), 3.0 * expected, 1e-12 * expected);
  NormalEquations eq(model.pose_size());
  term.Linearize(skinner, eq);
  EXPECT_NEAR(eq.cost, 3.0 * expected, 1e-12 * expected);
}

TEST(SurfaceTerm, DropsNonFiniteCorrespondences) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  std::vector<SurfaceCorrespondence> c = Correspond(skinner, 0.01, 7);
  const int n = static_cast<int>(c.size());
  c[0].point_in_camera.x() = std::nan("");
  c[1].normal_in_camera.y() = INFINITY;
  c[2].weight = 0;
  SurfaceTerm term;
  term.SetCorrespondences(c, model, Eigen::Isometry3d::Identity());
  EXPECT_EQ(term.size(), n - 3);
  EXPECT_EQ(term.num_dropped(), 3);
  EXPECT_TRUE(std::isfinite(term.Cost(skinner)));
}

TEST(SurfaceTerm, SparseAndDenseAccumulationAgree) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  std::mt19937 rng(9);
  skinner.SetPose(testing::RandomPose(model, rng));
  const auto c = Correspond(skinner, 0.01, 2);
  SurfaceTermOptions dense_options;
  dense_options.sparse_accumulation = false;
  SurfaceTermOptions sparse_options;
  sparse_options.sparse_accumulation = true;
  SurfaceTerm dense(dense_options);
  SurfaceTerm sparse(sparse_options);
  dense.SetCorrespondences(c, model, Eigen::Isometry3d::Identity());
  sparse.SetCorrespondences(c, model, Eigen::Isometry3d::Identity());
  NormalEquations a(model.pose_size());
  NormalEquations b(model.pose_size());
  dense.Linearize(skinner, a);
  sparse.Linearize(skinner, b);
  EXPECT_LT((a.JtJ - b.JtJ).cwiseAbs().maxCoeff(), 1e-12 * a.JtJ.cwiseAbs().maxCoeff());
  EXPECT_LT((a.Jtr - b.Jtr).cwiseAbs().maxCoeff(), 1e-12 * a.Jtr.cwiseAbs().maxCoeff());
}

}  // namespace
}  // namespace bodies
