#include "energy/contour_term.h"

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

// The model upright in front of the camera: model +Y (up) maps to camera -Y (image up), 3 m away.
Eigen::Isometry3d CameraFromModel() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.0, 0.4, 3.0);
  return t;
}

// Every `stride`-th vertex against its own projection moved `offset_px` along a fixed-angle
// normal that rotates with the vertex index.
std::vector<ContourCorrespondence> Correspond(const Skinner& skinner, const PinholeCamera& camera,
                                              double offset_px, int stride) {
  Eigen::VectorXd positions;
  skinner.PoseVertices(positions);
  std::vector<ContourCorrespondence> out;
  for (int v = 0; v < skinner.model().num_vertices(); v += stride) {
    const Eigen::Vector2d pixel =
        camera.Project(CameraFromModel() * Eigen::Vector3d(positions.segment<3>(3 * v)));
    const Eigen::Vector2d n(std::cos(0.3 * v), std::sin(0.3 * v));
    out.push_back({v, pixel + offset_px * n, n, v % 2 == 0 ? 1.0 : 0.25});
  }
  return out;
}

TEST(ContourTerm, LinearizationMatchesFiniteDifferencesOfItsCost) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  const PinholeCamera camera;
  std::mt19937 rng(21);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd pose = testing::RandomPose(model, rng, 0.5);
    skinner.SetPose(pose);
    ContourTermOptions options;
    options.weight = 1.0;  // pixels^2: a cost of order 10-1000, so the check sees relative errors
    ContourTerm term(options);
    term.SetCorrespondences(Correspond(skinner, camera, 3.0, 4), model, camera, CameraFromModel());
    const Eigen::VectorXd moved = pose + 0.02 * Eigen::VectorXd::Ones(pose.size());
    const testing::LinearizationErrors errors = testing::CheckGradient(term, skinner, moved);
    // Relative to gradients of ~1e3 px^2/rad; central differences leave ~1e-8.
    EXPECT_LT(errors.gradient, 1e-6);
    EXPECT_LT(errors.cost, 1e-12);
    skinner.SetPose(pose);
    term.SetCorrespondences(Correspond(skinner, camera, 0.0, 4), model, camera, CameraFromModel());
    EXPECT_LT(testing::CheckGaussNewtonMatrix(term, skinner, pose, rng), 1e-4);
  }
}

TEST(ContourTerm, ResidualIsTheSignedPixelDistanceAlongTheNormal) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  const PinholeCamera camera;
  std::vector<ContourCorrespondence> c = Correspond(skinner, camera, 0.0, 100);
  ASSERT_GE(c.size(), 2u);
  c.resize(2);
  // Offsets along the normal count; offsets along the contour (perpendicular) do not.
  const Eigen::Vector2d tangent0(-c[0].normal.y(), c[0].normal.x());
  c[0].pixel += 2.0 * c[0].normal + 5.0 * tangent0;
  c[1].pixel -= 3.0 * c[1].normal;
  ContourTermOptions options;
  options.weight = 0.5;
  ContourTerm term(options);
  term.SetCorrespondences(c, model, camera, CameraFromModel());
  const double expected = 0.5 * (c[0].weight * 4.0 + c[1].weight * 9.0);
  EXPECT_NEAR(term.Cost(skinner), expected, 1e-9);
}

TEST(ContourTerm, VerticesBehindTheCameraContributeNothing) {
  const BodyModel model = BranchedCylinder();
  Skinner skinner(model);
  const PinholeCamera camera;
  std::vector<ContourCorrespondence> c = Correspond(skinner, camera, 4.0, 50);
  Eigen::Isometry3d behind = CameraFromModel();
  behind.translation().z() = -3.0;
  ContourTerm term;
  term.SetCorrespondences(c, model, camera, behind);
  EXPECT_EQ(term.Cost(skinner), 0.0);
  NormalEquations eq(model.pose_size());
  term.Linearize(skinner, eq);
  EXPECT_EQ(eq.JtJ.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(eq.AllFinite());
}

}  // namespace
}  // namespace bodies
