#include "measure/cross_section.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/rotation.h"
#include "measure/polygon.h"
#include "model/primitive_models.h"
#include "model/skinning.h"

namespace bodies {
namespace {

// Ramanujan's second approximation of an ellipse perimeter (relative error ~h^5 / 2^17, far below
// a micrometre for the axes used here).
double EllipsePerimeter(double a, double b) {
  const double h = std::pow((a - b) / (a + b), 2);
  return M_PI * (a + b) * (1 + 3 * h / (10 + std::sqrt(4 - 3 * h)));
}

// Perimeter of the polygon through n points of the ellipse at parametric angles 2 pi k / n: the
// cylinder's rings, so the exact answer for a section of the tessellated surface.
double InscribedPerimeter(double a, double b, int n) {
  double perimeter = 0;
  for (int k = 0; k < n; ++k) {
    const double t0 = 2 * M_PI * k / n;
    const double t1 = 2 * M_PI * (k + 1) / n;
    perimeter += std::hypot(a * (std::cos(t1) - std::cos(t0)), b * (std::sin(t1) - std::sin(t0)));
  }
  return perimeter;
}

std::vector<int> AllTriangles(const BodyModel& model) {
  std::vector<int> ids(model.num_triangles());
  for (int t = 0; t < model.num_triangles(); ++t) ids[t] = t;
  return ids;
}

constexpr double kMillimetre = 1e-3;
// Sections of a polygonal prism reproduce the inscribed polygon up to rounding.
constexpr double kExact = 1e-9;

TEST(MeshSlicer, CircularCylinderSectionIsItsInscribedPolygon) {
  CylinderModelOptions options;
  options.radius_x_m = options.radius_z_m = 0.1;
  options.segments = 96;
  const BodyModel model = MakeCylinderModel(options);
  MeshSlicer slicer(model.triangles, model.num_vertices());
  EXPECT_EQ(slicer.CountBoundaryEdges(), 0);  // watertight: every contour must close
  CrossSection section;
  slicer.Slice(model.vertex_mean, AllTriangles(model), SlicePlane::Horizontal(0.37), section);
  ASSERT_EQ(section.size(), 1);
  EXPECT_TRUE(section.contours[0].closed);
  const double perimeter = ConvexHullPerimeter(section.Points(0));
  EXPECT_NEAR(perimeter, InscribedPerimeter(0.1, 0.1, 96), kExact);
  // 96 segments: the inscribed polygon is 2 pi r (pi/n)^2 / 6 = 0.11 mm short of the circle.
  EXPECT_NEAR(perimeter, 2 * M_PI * 0.1, kMillimetre);
}

TEST(MeshSlicer, EllipticCylinderSectionMatchesRamanujan) {
  CylinderModelOptions options;
  options.radius_x_m = 0.14;
  options.radius_z_m = 0.09;
  options.segments = 128;
  const BodyModel model = MakeCylinderModel(options);
  MeshSlicer slicer(model.triangles, model.num_vertices());
  CrossSection section;
  slicer.Slice(model.vertex_mean, AllTriangles(model), SlicePlane::Horizontal(0.61), section);
  ASSERT_EQ(section.size(), 1);
  const double perimeter = ConvexHullPerimeter(section.Points(0));
  EXPECT_NEAR(perimeter, InscribedPerimeter(0.14, 0.09, 128), kExact);
  EXPECT_NEAR(perimeter, EllipsePerimeter(0.14, 0.09), kMillimetre);
  EXPECT_GT(EllipsePerimeter(0.14, 0.09) - perimeter, 0);  // inscribed: always shorter
}

TEST(MeshSlicer, PlaneThroughARingOfVerticesGivesOneClosedContour) {
  CylinderModelOptions options;
  options.segments = 64;
  const BodyModel model = MakeCylinderModel(options);
  MeshSlicer slicer(model.triangles, model.num_vertices());
  CrossSection section;
  // Exactly the height of ring 10, computed as the model computes it: every ring vertex has
  // signed distance 0.
  const double ring_height = static_cast<double>(10) / (options.rings - 1) * options.length_m;
  slicer.Slice(model.vertex_mean, AllTriangles(model), SlicePlane::Horizontal(ring_height),
               section);
  ASSERT_EQ(section.size(), 1);
  EXPECT_TRUE(section.contours[0].closed);
  EXPECT_NEAR(ConvexHullPerimeter(section.Points(0)), InscribedPerimeter(0.1, 0.1, 64), kExact);
  // The bottom cap and ring 0 lie exactly in y = 0: all of them count as above, nothing crosses.
  slicer.Slice(model.vertex_mean, AllTriangles(model), SlicePlane::Horizontal(0.0), section);
  EXPECT_EQ(section.size(), 0);
}

TEST(MeshSlicer, PlaneThroughALoneApexDropsTheZeroLengthLoop) {
  // A square pyramid, apex up at y = 1, closed by its base.
  const std::vector<Eigen::Vector3i> triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4},
                                                  {0, 4, 1}, {1, 3, 2}, {1, 4, 3}};
  Eigen::VectorXd vertices(15);
  vertices << 0, 1, 0, 1, 0, 1, 1, 0, -1, -1, 0, -1, -1, 0, 1;
  MeshSlicer slicer(triangles, 5);
  const std::vector<int> ids = {0, 1, 2, 3, 4, 5};
  CrossSection section;
  slicer.Slice(vertices, ids, SlicePlane::Horizontal(1.0), section);
  EXPECT_EQ(section.size(), 0);
  slicer.Slice(vertices, ids, SlicePlane::Horizontal(0.5), section);
  ASSERT_EQ(section.size(), 1);
  EXPECT_NEAR(ConvexHullPerimeter(section.Points(0)), 4.0, kExact);  // square of side 1
}

TEST(MeshSlicer, SectionPerpendicularToARotatedAxisMatchesTheRestSection) {
  CylinderModelOptions options;
  options.radius_x_m = 0.12;
  options.radius_z_m = 0.08;
  options.segments = 128;
  const BodyModel model = MakeCylinderModel(options);
  Skinner skinner(model);
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(model.pose_size());
  pose.head<6>() << 0.2, -0.1, 0.3, 0.4, 0.7, -0.5;  // translation, root yaw/pitch/roll
  skinner.SetPose(pose);
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  // The zero-angle bones move rigidly with the root: the axis is the root's rotated +Y.
  const Eigen::Vector3d axis = skinner.bone_rotation(0) * Eigen::Vector3d::UnitY();
  const Eigen::Vector3d centre = skinner.joint_position(0) + 0.5 * axis;
  ASSERT_GT(std::abs(axis.x()) + std::abs(axis.z()), 0.5);  // really tilted
  MeshSlicer slicer(model.triangles, model.num_vertices());
  CrossSection section;
  slicer.Slice(posed, AllTriangles(model), SlicePlane::Through(centre, axis), section);
  ASSERT_EQ(section.size(), 1);
  EXPECT_EQ(section.FindContaining(Eigen::Vector2d::Zero()), 0);
  const double perimeter = ConvexHullPerimeter(section.Points(0));
  EXPECT_NEAR(perimeter, InscribedPerimeter(0.12, 0.08, 128), 1e-8);
  EXPECT_NEAR(perimeter, EllipsePerimeter(0.12, 0.08), kMillimetre);
}

TEST(MeshSlicer, ObliqueSectionOfACircularCylinderIsAnEllipse) {
  CylinderModelOptions options;
  options.segments = 192;
  const BodyModel model = MakeCylinderModel(options);
  const double tilt = 35 * M_PI / 180;
  const Eigen::Vector3d normal(std::sin(tilt), std::cos(tilt), 0);
  MeshSlicer slicer(model.triangles, model.num_vertices());
  CrossSection section;
  slicer.Slice(model.vertex_mean, AllTriangles(model),
               SlicePlane::Through(Eigen::Vector3d(0, 0.45, 0), normal), section);
  ASSERT_EQ(section.size(), 1);
  // Semi-axes r and r / cos(tilt); 192 segments keep the polygon error near 0.03 mm.
  EXPECT_NEAR(ConvexHullPerimeter(section.Points(0)), EllipsePerimeter(0.1, 0.1 / std::cos(tilt)),
              kMillimetre);
}

TEST(MeshSlicer, SeparateTubesGiveSeparateContoursFoundByContainment) {
  CylinderModelOptions options;
  options.with_branch = true;
  const BodyModel model = MakeCylinderModel(options);
  MeshSlicer slicer(model.triangles, model.num_vertices());
  CrossSection section;
  // The branch runs along +X from x = 0.12 at height 0.45 with a 0.04 m radius in Y.
  slicer.Slice(model.vertex_mean, AllTriangles(model), SlicePlane::Horizontal(0.46), section);
  ASSERT_EQ(section.size(), 2);
  const int main_tube = section.FindContaining({0.0, 0.0});
  const int branch = section.FindContaining({0.3, 0.0});
  EXPECT_GE(main_tube, 0);
  EXPECT_GE(branch, 0);
  EXPECT_NE(main_tube, branch);
  EXPECT_EQ(section.FindContaining({0.7, 0.0}), -1);
  EXPECT_NEAR(ConvexHullPerimeter(section.Points(main_tube)), InscribedPerimeter(0.1, 0.1, 48),
              kExact);
}

TEST(MeshSlicer, HoleInTheMeshGivesAnOpenContourClosedByItsChord) {
  CylinderModelOptions options;
  const BodyModel model = MakeCylinderModel(options);
  // Drop the two triangles of one quad between rings 12 and 13 (the first side triangles are
  // 2 per quad, ring by ring).
  const int hole_quad = 12 * options.segments + 5;
  std::vector<int> ids;
  for (int t = 0; t < model.num_triangles(); ++t) {
    if (t != 2 * hole_quad && t != 2 * hole_quad + 1) ids.push_back(t);
  }
  MeshSlicer slicer(model.triangles, model.num_vertices());
  CrossSection section;
  const double height = 12.5 / (options.rings - 1) * options.length_m;
  slicer.Slice(model.vertex_mean, ids, SlicePlane::Horizontal(height), section);
  ASSERT_EQ(section.size(), 1);
  EXPECT_FALSE(section.contours[0].closed);
  EXPECT_EQ(section.FindContaining({0.0, 0.0}), 0);
  // The lost crossing lies on a chord of the others, so the hull is unchanged.
  EXPECT_NEAR(ConvexHullPerimeter(section.Points(0)), InscribedPerimeter(0.1, 0.1, 48), kExact);
}

TEST(HeightIndex, CandidatesGiveTheSameSectionsAsAllTriangles) {
  CylinderModelOptions options;
  options.with_branch = true;
  const BodyModel model = MakeCylinderModel(options);
  const std::vector<int> all = AllTriangles(model);
  HeightIndex index;
  index.Build(model.vertex_mean, model.triangles, all, 0.01);
  MeshSlicer slicer(model.triangles, model.num_vertices());
  CrossSection from_all;
  CrossSection from_index;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> height(-0.05, 0.95);
  for (int trial = 0; trial < 50; ++trial) {
    const double y = height(rng);
    slicer.Slice(model.vertex_mean, all, SlicePlane::Horizontal(y), from_all);
    const auto candidates = index.Candidates(y);
    EXPECT_LT(candidates.size(), all.size() / 4);
    slicer.Slice(model.vertex_mean, candidates, SlicePlane::Horizontal(y), from_index);
    ASSERT_EQ(from_all.size(), from_index.size()) << "y = " << y;
    EXPECT_NEAR(ConvexHullPerimeter(from_all.points), ConvexHullPerimeter(from_index.points),
                kExact);
  }
}

}  // namespace
}  // namespace bodies
