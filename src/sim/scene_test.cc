#include "sim/scene.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace bodies {
namespace {

// Signed volume of a closed mesh: positive when it is wound counter-clockwise seen from outside.
double SignedVolume(const SceneObject& object) {
  double volume = 0;
  const auto p = [&](int i) {
    return Eigen::Vector3d(object.vertices[3 * i], object.vertices[3 * i + 1],
                           object.vertices[3 * i + 2]);
  };
  for (const Eigen::Vector3i& t : object.triangles)
    volume += p(t[0]).dot(p(t[1]).cross(p(t[2]))) / 6;
  return volume;
}

TEST(Scene, BoxesAndCylindersAreClosedOutwardMeshesOfTheRightVolume) {
  const SceneObject box = MakeBox({0.3, 0, -0.2}, {0.4, 0.5, 0.6}, 0.7);
  EXPECT_EQ(box.triangles.size(), 12u);
  EXPECT_NEAR(SignedVolume(box), 0.4 * 0.5 * 0.6, 1e-12);
  const int segments = 48;
  const SceneObject cylinder = MakeCylinder({-0.5, 0, 0.4}, 0.2, 0.9, segments);
  // A prism on a regular 48-gon: (n/2) r^2 sin(2 pi / n) h.
  EXPECT_NEAR(SignedVolume(cylinder), segments / 2.0 * 0.04 * std::sin(2 * M_PI / segments) * 0.9,
              1e-12);
}

TEST(Scene, SameSeedSameSceneAndClutterStaysOutOfThePersonsWay) {
  SceneOptions options;
  options.clutter_count = 6;
  const Scene a = MakeScene(options, 42);
  const Scene b = MakeScene(options, 42);
  const Scene c = MakeScene(options, 43);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i)
    EXPECT_EQ(a.objects[i].vertices, b.objects[i].vertices);
  ASSERT_GE(a.objects.size(), 2u + 4u);  // floor, wall, and most of the clutter placed
  ASSERT_GE(c.objects.size(), 3u);
  EXPECT_NE(a.objects[2].vertices, c.objects[2].vertices);
  EXPECT_EQ(a.objects[0].name, "floor");
  EXPECT_EQ(a.objects[1].name, "wall");
  for (std::size_t i = 2; i < a.objects.size(); ++i) {
    const SceneObject& o = a.objects[i];
    EXPECT_EQ(o.object_id, static_cast<int>(i) + 1);
    for (std::size_t v = 0; v < o.vertices.size(); v += 3) {
      const double x = o.vertices[v], y = o.vertices[v + 1], z = o.vertices[v + 2];
      EXPECT_GE(y, -1e-12);                                                // on the floor
      EXPECT_GT(z, -options.wall_distance_m - 1e-9);                       // in front of the wall
      EXPECT_GT(std::hypot(x, z), options.keep_out_radius_m);              // clear of the person
      EXPECT_FALSE(z > 0 && std::abs(x) < options.corridor_half_width_m);  // clear of the view
    }
  }
}

TEST(Scene, FurnitureStandsOnTheFloorBesideThePersonWithoutOverlapping) {
  SceneOptions options;
  options.furniture_count = 3;  // one more than fits on one side
  const Scene scene = MakeScene(options, 9);
  const Scene without = MakeScene(
      [&] {
        SceneOptions o = options;
        o.furniture_count = 0;
        return o;
      }(),
      9);
  ASSERT_GE(scene.furniture.size(), 2u);
  const std::size_t first = scene.objects.size() - scene.furniture.size();
  for (std::size_t i = 0; i < scene.furniture.size(); ++i) {
    const FurniturePiece& piece = scene.furniture[i];
    const SceneObject& object = scene.objects[first + i];
    EXPECT_EQ(object.name, piece.kind);
    EXPECT_EQ(object.object_id, static_cast<int>(first + i) + 1);
    EXPECT_EQ(piece.kind == "chair", i % 2 == 0);  // chairs alternate with tables or boxes
    // A chair is six boxes (seat, back, four legs), a table five, a carton one.
    const std::size_t boxes = piece.kind == "chair" ? 6 : piece.kind == "table" ? 5 : 1;
    EXPECT_EQ(object.triangles.size(), 12 * boxes);
    EXPECT_GE(piece.gap_m, options.furniture_min_gap_m);
    EXPECT_LE(piece.gap_m, options.furniture_max_gap_m);
    EXPECT_LE(std::abs(piece.base_centre.z()), options.furniture_max_depth_m);
    double lowest = INFINITY;
    for (std::size_t v = 0; v < object.vertices.size(); v += 3) {
      lowest = std::min(lowest, object.vertices[v + 1]);
      const Eigen::Vector2d from_centre(object.vertices[v] - piece.base_centre.x(),
                                        object.vertices[v + 2] - piece.base_centre.z());
      EXPECT_LE(from_centre.norm(), piece.radius_m + 1e-9);
      EXPECT_GE(std::hypot(object.vertices[v], object.vertices[v + 2]), piece.gap_m - 1e-9);
    }
    EXPECT_NEAR(lowest, 0.0, 1e-12);  // on the floor
    for (std::size_t j = 0; j < i; ++j) {
      const FurniturePiece& other = scene.furniture[j];
      EXPECT_GE((piece.base_centre - other.base_centre).norm(),
                piece.radius_m + other.radius_m - 1e-9);
    }
  }
  // The clutter draws are those of the scene without furniture where nothing was in the way.
  EXPECT_EQ(scene.objects[2].name, without.objects[2].name);
}

TEST(Scene, BadOptionsAreInputErrors) {
  SceneOptions options;
  options.clutter_max_size_m = 0.1;  // below the minimum size
  EXPECT_THROW(MakeScene(options, 1), InputError);
  options = {};
  options.furniture_count = -1;
  EXPECT_THROW(MakeScene(options, 1), InputError);
  options = {};
  options.furniture_min_gap_m = 1.5;  // above the maximum gap
  EXPECT_THROW(MakeScene(options, 1), InputError);
}

TEST(Scene, CameraAtHeightLooksAtTheTargetLevelWithPersonsLeftOnTheRight) {
  const double height = 1.1, distance = 2.6, target = 0.9;
  const Eigen::Isometry3d camera_from_world =
      CameraFromWorldAtHeight(height, distance, TiltToLookAt(height, distance, target));
  const PinholeCamera camera;
  // The target point projects to the principal point.
  const Eigen::Vector3d target_in_camera = camera_from_world * Eigen::Vector3d(0, target, 0);
  EXPECT_NEAR(target_in_camera.x(), 0, 1e-12);
  EXPECT_NEAR(target_in_camera.y(), 0, 1e-12);
  EXPECT_NEAR(target_in_camera.z(), std::hypot(distance, height - target), 1e-12);
  // The camera sits at its position; world +X (the person's left) is image right, up is image up.
  EXPECT_LT(
      (camera_from_world.inverse().translation() - Eigen::Vector3d(0, height, distance)).norm(),
      1e-12);
  const Eigen::Vector2d centre = camera.Project(camera_from_world * Eigen::Vector3d(0, target, 0));
  const Eigen::Vector2d left = camera.Project(camera_from_world * Eigen::Vector3d(0.2, target, 0));
  const Eigen::Vector2d up =
      camera.Project(camera_from_world * Eigen::Vector3d(0, target + 0.2, 0));
  EXPECT_GT(left.x(), centre.x());
  EXPECT_NEAR(left.y(), centre.y(), 1e-9);
  EXPECT_LT(up.y(), centre.y());
}

TEST(Scene, RenderedRoomShowsWallAboveAndFloorBelowAtTheirTrueDepth) {
  SceneOptions options;
  options.clutter_count = 0;
  const Scene scene = MakeScene(options, 1);
  std::vector<MeshView> views;
  scene.AppendViews(views);
  const PinholeCamera camera;
  const double height = 1.0, distance = 2.5;
  const Eigen::Isometry3d camera_from_world = CameraFromWorldAtHeight(height, distance, 0.0);
  Rasterizer rasterizer;
  RenderBuffers out;
  rasterizer.Render(camera, camera_from_world, views, out);
  // Level camera: the wall fills the upper half at distance + wall_distance, the floor the
  // bottom rows, at the depth where the ray meets y = 0.
  const double wall_z = distance + options.wall_distance_m;
  EXPECT_EQ(out.object_id(320, 100), 2);
  EXPECT_NEAR(out.depth_m(320, 100), wall_z, 1e-5);
  EXPECT_EQ(out.object_id(320, 470), 1);
  const double ray_y = (470 - camera.cy) / camera.fy;
  EXPECT_NEAR(out.depth_m(320, 470), height / ray_y, 1e-4);
}

}  // namespace
}  // namespace bodies
