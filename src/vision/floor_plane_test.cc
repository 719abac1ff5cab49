#include "vision/floor_plane.h"

#include <gtest/gtest.h>

#include <numbers>

#include "vision/test_scenes.h"

namespace bodies {
namespace {

namespace ts = testing_scenes;

constexpr double kDegree = std::numbers::pi / 180.0;

// A room: floor, back wall, a side wall, a table-sized box and a ball on the floor.
ts::Scene Room(double camera_height, double tilt) {
  ts::Scene scene;
  scene.planes.push_back(ts::FloorPlane(camera_height, tilt));
  const Eigen::Vector3d up = ts::UpVector(tilt);
  const Eigen::Vector3d forward = up.cross(Eigen::Vector3d::UnitX());  // horizontal, into the view
  scene.planes.push_back({-forward, forward.dot(forward * 4.5)});      // back wall 4.5 m ahead
  scene.planes.push_back({Eigen::Vector3d::UnitX(), 1.6});             // side wall at x = -1.6
  Eigen::Matrix3d axes;
  axes << Eigen::Vector3d::UnitX(), up, forward;
  const Eigen::Vector3d on_floor = -camera_height * up;  // below the camera
  scene.boxes.push_back({on_floor + 2.8 * forward + 0.9 * Eigen::Vector3d::UnitX() + 0.375 * up,
                         axes, Eigen::Vector3d(0.4, 0.375, 0.3)});
  scene.spheres.push_back(
      {on_floor + 2.2 * forward - 0.6 * Eigen::Vector3d::UnitX() + 0.15 * up, 0.15});
  return scene;
}

TEST(FloorPlane, RecoveredWithinOneCentimetreAndOneDegreeUnderNoise) {
  const PinholeCamera camera = ts::DefaultCamera();
  for (const auto& [height, tilt] :
       {std::pair{1.3, 0.25}, std::pair{0.9, 0.05}, std::pair{2.2, 0.45}}) {
    ts::NoiseOptions noise;
    noise.axial_sigma_scale = 1.0;
    const ts::Rendered rendered = ts::Render(Room(height, tilt), camera, noise);
    OrganizedPoints points;
    points.Compute(rendered.depth, noise.depth_scale, camera);
    FloorPlaneFinder finder;
    const FloorPlane floor = finder.Find(points);
    ASSERT_TRUE(floor.found()) << height << " " << tilt;
    const double angle = ts::AngleBetween(floor.normal_in_camera, ts::UpVector(tilt).cast<float>());
    std::printf(
        "[floor] height %.2f tilt %.2f: angle error %.3f deg, height error %.2f mm, %d inliers\n",
        height, tilt, angle / kDegree, 1000.0 * (floor.offset - height), floor.inliers);
    EXPECT_LT(angle, 1.0 * kDegree);
    EXPECT_NEAR(floor.offset, height, 0.01);
    EXPECT_GT(floor.inliers, 20000);
  }
}

// A wall 3 m ahead of a level camera 1 m up: the floor is a strip along the image's bottom, a
// tenth of the points, which uniform three-point draws hit together once in a thousand.
TEST(FloorPlane, AFloorStripBelowANearWallIsFound) {
  const PinholeCamera camera = ts::DefaultCamera();
  ts::Scene scene;
  const double tilt = 0.0, height = 1.0;
  scene.planes.push_back(ts::FloorPlane(height, tilt));
  const Eigen::Vector3d forward = ts::UpVector(tilt).cross(Eigen::Vector3d::UnitX());
  scene.planes.push_back({-forward, forward.dot(forward * 3.0)});
  ts::NoiseOptions noise;
  noise.axial_sigma_scale = 1.0;
  const ts::Rendered rendered = ts::Render(scene, camera, noise);
  int floor_pixels = 0, valid = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      valid += rendered.depth(x, y) > 0 ? 1 : 0;
      floor_pixels += rendered.object(x, y) == ts::PlaneId(scene, 0) ? 1 : 0;
    }
  }
  ASSERT_LT(floor_pixels, valid / 5);  // the scene is what the test says
  OrganizedPoints points;
  points.Compute(rendered.depth, noise.depth_scale, camera);
  FloorPlaneFinder finder;
  const FloorPlane floor = finder.Find(points);
  ASSERT_TRUE(floor.found());
  EXPECT_LT(ts::AngleBetween(floor.normal_in_camera, ts::UpVector(tilt).cast<float>()),
            1.0 * kDegree);
  // Seen 67-72 degrees off its normal and 2.4-3 m away, the strip's noise is about 2 cm (the
  // room's near floor above gives 1 cm): its height is known to a quantization step.
  EXPECT_NEAR(floor.offset, height, 0.03);
}

TEST(FloorPlane, SameSeedSamePlane) {
  const PinholeCamera camera = ts::DefaultCamera();
  ts::NoiseOptions noise;
  noise.axial_sigma_scale = 1.0;
  const ts::Rendered rendered = ts::Render(Room(1.3, 0.25), camera, noise);
  OrganizedPoints points;
  points.Compute(rendered.depth, noise.depth_scale, camera);
  FloorPlaneFinder a, b;
  const FloorPlane first = a.Find(points);
  const FloorPlane second = b.Find(points);
  EXPECT_EQ(first.normal_in_camera, second.normal_in_camera);
  EXPECT_EQ(first.offset, second.offset);
  EXPECT_EQ(first.inliers, second.inliers);
}

TEST(FloorPlane, WallsAloneAreNoFloor) {
  ts::Scene scene;
  scene.planes.push_back({Eigen::Vector3d(0, 0, -1), 3.0});
  scene.planes.push_back({Eigen::Vector3d(0.7071, 0, -0.7071), 1.2});
  const PinholeCamera camera = ts::DefaultCamera();
  const ts::Rendered rendered = ts::Render(scene, camera, {});
  OrganizedPoints points;
  points.Compute(rendered.depth, 0.001, camera);
  FloorPlaneFinder finder;
  const FloorPlane floor = finder.Find(points);
  EXPECT_EQ(floor.status, FloorStatus::kNoFloor);
  EXPECT_FALSE(floor.found());
}

TEST(FloorPlane, AFloorOutsideTheHeightRangeIsNoFloor) {
  const PinholeCamera camera = ts::DefaultCamera();
  ts::Scene scene;
  scene.planes.push_back(ts::FloorPlane(1.3, 0.3));
  const ts::Rendered rendered = ts::Render(scene, camera, {});
  OrganizedPoints points;
  points.Compute(rendered.depth, 0.001, camera);
  FloorPlaneOptions options;
  options.max_camera_height_m = 1.0;
  FloorPlaneFinder finder(options);
  EXPECT_EQ(finder.Find(points).status, FloorStatus::kNoFloor);
}

TEST(FloorPlane, AnEmptyFrameHasTooFewPoints) {
  const PinholeCamera camera = ts::DefaultCamera();
  const Image<std::uint16_t> depth(camera.width, camera.height, 0);
  OrganizedPoints points;
  points.Compute(depth, 0.001, camera);
  FloorPlaneFinder finder;
  EXPECT_EQ(finder.Find(points).status, FloorStatus::kTooFewPoints);
}

}  // namespace
}  // namespace bodies
