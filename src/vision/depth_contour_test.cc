#include "vision/depth_contour.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "vision/test_scenes.h"

namespace bodies {
namespace {

namespace ts = testing_scenes;

constexpr double kDegree = std::numbers::pi / 180.0;

double Angle2d(const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
  return std::acos(std::clamp(static_cast<double>(a.normalized().dot(b.normalized())), -1.0, 1.0));
}

TEST(DepthContour, RectangleContourLiesOnItsBorderWithOutwardNormals) {
  // A frontal 0.6 x 0.8 m rectangle at 2 m in front of a wall at 3 m.
  ts::Scene scene;
  scene.planes.push_back({Eigen::Vector3d(0, 0, -1), 3.0});
  scene.boxes.push_back({Eigen::Vector3d(0.05, -0.02, 2.1), Eigen::Matrix3d::Identity(),
                         Eigen::Vector3d(0.3, 0.4, 0.1)});
  const PinholeCamera camera = ts::DefaultCamera();
  ts::NoiseOptions noise;
  noise.axial_sigma_scale = 1.0;
  const ts::Rendered rendered = ts::Render(scene, camera, noise);
  Image<float> depth(camera.width, camera.height, 0.0f);
  Image<std::uint8_t> mask(camera.width, camera.height, 0);
  int x0 = camera.width, x1 = -1, y0 = camera.height, y1 = -1;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      depth(x, y) = 0.001f * rendered.depth(x, y);
      if (rendered.object(x, y) != ts::BoxId(scene, 0)) continue;
      mask(x, y) = 255;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  }
  DepthContourExtractor extractor;
  std::vector<ContourPixel> contour;
  extractor.Extract(depth, mask, &contour);
  const int perimeter = 2 * (x1 - x0 + 1) + 2 * (y1 - y0 + 1) - 4;
  // Axial noise (6.7 mm at 2.1 m, independent per pixel here, plus 13 mm quantization steps)
  // makes a few interior pixels differ by more than 3 cm from two neighbours.
  EXPECT_GE(static_cast<int>(contour.size()), perimeter - 4);
  EXPECT_LE(static_cast<int>(contour.size()), perimeter + perimeter / 15);
  double worst_deg = 0.0, sum_deg = 0.0;
  int measured = 0;
  int on_border = 0;
  for (const ContourPixel& c : contour) {
    const int x = c.pixel.x(), y = c.pixel.y();
    ASSERT_NE(mask(x, y), 0);
    const int dx = std::min(x - x0, x1 - x), dy = std::min(y - y0, y1 - y);
    if (std::min(dx, dy) > 0) continue;
    ++on_border;
    EXPECT_NEAR(c.normal.norm(), 1.0f, 1e-5f);
    // Away from the corners the outward normal is the border's axis direction.
    if (std::max(dx, dy) < 4) continue;
    const Eigen::Vector2f outward = dx == 0 ? Eigen::Vector2f(x - x0 == 0 ? -1.0f : 1.0f, 0.0f)
                                            : Eigen::Vector2f(0.0f, y - y0 == 0 ? -1.0f : 1.0f);
    const double error_deg = Angle2d(c.normal, outward) / kDegree;
    worst_deg = std::max(worst_deg, error_deg);
    sum_deg += error_deg;
    ++measured;
  }
  std::printf(
      "[contour] %zu pixels, perimeter %d, %d on the border, normal error mean %.2f worst %.2f "
      "deg\n",
      contour.size(), perimeter, on_border, sum_deg / measured, worst_deg);
  EXPECT_GE(on_border, perimeter - 4);
  EXPECT_LT(sum_deg / measured, 1.0);
  // Noise holes near the border bend the blurred mask locally.
  EXPECT_LT(worst_deg, 5.0);
}

TEST(DepthContour, BoundaryWhenFewerThanSevenOfEightNeighboursAreNear) {
  // A 5x5 patch at 2 m (pixels 2..6 of a 9x9 image with no data around it), all in the mask;
  // the patch's centre (4, 4) loses neighbours one by one.
  Image<float> depth(9, 9, 0.0f);
  const auto fill_patch = [&depth] {
    for (int y = 2; y < 7; ++y) {
      for (int x = 2; x < 7; ++x) depth(x, y) = 2.0f;
    }
  };
  fill_patch();
  const Image<std::uint8_t> mask(9, 9, 255);
  DepthContourExtractor extractor;
  std::vector<ContourPixel> contour;
  const auto centre_is_boundary = [&] {
    extractor.Extract(depth, mask, &contour);
    return std::any_of(contour.begin(), contour.end(),
                       [](const ContourPixel& c) { return c.pixel == Eigen::Vector2i(4, 4); });
  };
  EXPECT_FALSE(centre_is_boundary());
  depth(3, 3) = 2.029f;  // within 3 cm: still near
  EXPECT_FALSE(centre_is_boundary());
  depth(3, 3) = 2.2f;  // 7 of 8 near: not a boundary
  EXPECT_FALSE(centre_is_boundary());
  depth(5, 5) = 0.0f;  // missing counts as far: 6 of 8
  EXPECT_TRUE(centre_is_boundary());
  // The patch's ring (3 or 5 near neighbours) is the boundary, with normals pointing out.
  fill_patch();
  extractor.Extract(depth, mask, &contour);
  EXPECT_EQ(contour.size(), 16u);
  for (const ContourPixel& c : contour) {
    EXPECT_GT(c.normal.dot((c.pixel - Eigen::Vector2i(4, 4)).cast<float>()), 0.0f)
        << c.pixel.transpose();
  }
}

TEST(DepthContour, OcclusionInsideTheMaskPointsAwayFromTheNearerSurface) {
  // An "arm" (vertical bar at 1.8 m) in front of a "torso" (plate at 2.0 m), both in the mask.
  const int width = 80, height = 60;
  Image<float> depth(width, height, 0.0f);
  Image<std::uint8_t> mask(width, height, 0);
  for (int y = 10; y < 50; ++y) {
    for (int x = 10; x < 70; ++x) {
      depth(x, y) = (x >= 35 && x < 45) ? 1.8f : 2.0f;
      mask(x, y) = 255;
    }
  }
  DepthContourExtractor extractor;
  std::vector<ContourPixel> contour;
  extractor.Extract(depth, mask, &contour);
  int checked = 0;
  for (const ContourPixel& c : contour) {
    if (c.pixel.y() < 20 || c.pixel.y() >= 40) continue;
    if (c.pixel.x() == 35) {  // the arm's left edge: outward is -x
      EXPECT_LT(Angle2d(c.normal, Eigen::Vector2f(-1, 0)), 1.0 * kDegree);
      ++checked;
    } else if (c.pixel.x() == 44) {
      EXPECT_LT(Angle2d(c.normal, Eigen::Vector2f(1, 0)), 1.0 * kDegree);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 40);
}

TEST(DepthContour, RejectsAMaskOfAnotherSize) {
  DepthContourExtractor extractor;
  std::vector<ContourPixel> contour;
  EXPECT_THROW(extractor.Extract(Image<float>(8, 8), Image<std::uint8_t>(8, 7), &contour),
               InputError);
}

}  // namespace
}  // namespace bodies
