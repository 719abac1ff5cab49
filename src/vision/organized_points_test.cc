#include "vision/organized_points.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace bodies {
namespace {

PinholeCamera SmallCamera() {
  PinholeCamera camera;
  camera.width = 8;
  camera.height = 6;
  camera.fx = 500.0;
  camera.fy = 510.0;
  camera.cx = 3.5;
  camera.cy = 2.5;
  return camera;
}

TEST(OrganizedPoints, UnprojectsLikeTheCamera) {
  const PinholeCamera camera = SmallCamera();
  Image<std::uint16_t> depth(camera.width, camera.height, 0);
  depth(7, 1) = 1500;
  depth(0, 5) = 4000;
  OrganizedPoints points;
  points.Compute(depth, 0.001, camera);
  for (const auto& [u, v, z] : {std::tuple{7, 1, 1.5}, std::tuple{0, 5, 4.0}}) {
    const Eigen::Vector3d expected = camera.Unproject(u, v, z);
    EXPECT_NEAR((points.points()(u, v).cast<double>() - expected).norm(), 0.0, 1e-6);
    EXPECT_FLOAT_EQ(points.depth_m()(u, v), static_cast<float>(z));
    EXPECT_TRUE(points.IsValid(u, v));
  }
  EXPECT_FALSE(points.IsValid(3, 3));
  EXPECT_EQ(points.points()(3, 3), Eigen::Vector3f::Zero());
}

TEST(OrganizedPoints, ReusesItsBuffersAcrossFrames) {
  const PinholeCamera camera = SmallCamera();
  Image<std::uint16_t> depth(camera.width, camera.height, 1000);
  OrganizedPoints points;
  points.Compute(depth, 0.001, camera);
  const Eigen::Vector3f* first = points.points().data();
  depth.Fill(2000);
  points.Compute(depth, 0.001, camera);
  EXPECT_EQ(points.points().data(), first);
  EXPECT_FLOAT_EQ(points.depth_m()(2, 2), 2.0f);
}

TEST(OrganizedPoints, RejectsAnImageOfTheWrongSize) {
  Image<std::uint16_t> depth(7, 6, 0);
  OrganizedPoints points;
  try {
    points.Compute(depth, 0.001, SmallCamera(), "seq/depth/000003.png");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("seq/depth/000003.png"), std::string::npos);
    EXPECT_NE(std::string(error.what()).find("7x6"), std::string::npos);
  }
}

TEST(OrganizedPoints, RejectsANonPositiveOrNanDepthScale) {
  const PinholeCamera camera = SmallCamera();
  Image<std::uint16_t> depth(camera.width, camera.height, 0);
  OrganizedPoints points;
  EXPECT_THROW(points.Compute(depth, 0.0, camera), InputError);
  EXPECT_THROW(points.Compute(depth, std::nan(""), camera), InputError);
}

}  // namespace
}  // namespace bodies
