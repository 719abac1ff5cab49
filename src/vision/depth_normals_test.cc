#include "vision/depth_normals.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vision/test_scenes.h"

namespace bodies {
namespace {

namespace ts = testing_scenes;

constexpr double kDegree = std::numbers::pi / 180.0;

struct AngleStats {
  double mean_deg = 0.0;
  double median_deg = 0.0;
  int count = 0;
};

// Angle errors over the pixels of `object` whose whole normal window lies on it (its edges are
// where the estimator must refuse to mix surfaces, checked separately).
AngleStats Errors(const ts::Rendered& rendered, const Image<Eigen::Vector3f>& normals, int object,
                  int radius) {
  std::vector<double> errors;
  for (int y = radius; y < normals.height() - radius; ++y) {
    for (int x = radius; x < normals.width() - radius; ++x) {
      bool inside = true;
      for (int dy = -radius; dy <= radius && inside; ++dy) {
        for (int dx = -radius; dx <= radius && inside; ++dx)
          inside = rendered.object(x + dx, y + dy) == object;
      }
      if (!inside || normals(x, y).isZero()) continue;
      errors.push_back(ts::AngleBetween(normals(x, y), rendered.true_normals(x, y)) / kDegree);
    }
  }
  AngleStats stats;
  stats.count = static_cast<int>(errors.size());
  if (errors.empty()) return stats;
  for (const double e : errors) stats.mean_deg += e;
  stats.mean_deg /= static_cast<double>(errors.size());
  std::nth_element(errors.begin(), errors.begin() + static_cast<long>(errors.size() / 2),
                   errors.end());
  stats.median_deg = errors[errors.size() / 2];
  return stats;
}

AngleStats MeasureScene(const ts::Scene& scene, int object, const char* name) {
  const PinholeCamera camera = ts::DefaultCamera();
  ts::NoiseOptions noise;  // quantization + the axial noise of Kinect v1
  noise.axial_sigma_scale = 1.0;
  const ts::Rendered rendered = ts::Render(scene, camera, noise);
  OrganizedPoints points;
  points.Compute(rendered.depth, noise.depth_scale, camera);
  NormalEstimator estimator;
  Image<Eigen::Vector3f> normals;
  estimator.ComputeAll(points, &normals);
  const AngleStats stats = Errors(rendered, normals, object, estimator.options().window_radius_px);
  std::printf("[normals] %s: mean %.2f deg, median %.2f deg over %d px\n", name, stats.mean_deg,
              stats.median_deg, stats.count);
  return stats;
}

TEST(DepthNormals, PlaneAtFortyFiveDegreesUnderKinectNoise) {
  ts::Scene scene;
  const Eigen::Vector3d normal(std::sin(45 * kDegree), 0.0, -std::cos(45 * kDegree));
  scene.planes.push_back({normal, -normal.dot(Eigen::Vector3d(0, 0, 1.8))});
  const AngleStats stats = MeasureScene(scene, 0, "plane 45 deg at 1.8 m");
  EXPECT_GT(stats.count, 200000);
  EXPECT_LT(stats.mean_deg, 4.5);
  EXPECT_LT(stats.median_deg, 4.0);
}

TEST(DepthNormals, SphereUnderKinectNoise) {
  ts::Scene scene;
  scene.spheres.push_back({Eigen::Vector3d(0.0, 0.0, 1.8), 0.35});
  const AngleStats stats = MeasureScene(scene, 0, "sphere r 0.35 m at 1.8 m");
  EXPECT_GT(stats.count, 20000);
  EXPECT_LT(stats.mean_deg, 4.0);
  EXPECT_LT(stats.median_deg, 3.5);
}

TEST(DepthNormals, CylinderUnderKinectNoise) {
  ts::Scene scene;
  scene.cylinders.push_back({Eigen::Vector3d(0.0, -0.6, 1.8), Eigen::Vector3d::UnitY(), 0.12, 1.2});
  const AngleStats stats = MeasureScene(scene, 0, "cylinder r 0.12 m at 1.8 m");
  EXPECT_GT(stats.count, 10000);
  EXPECT_LT(stats.mean_deg, 5.5);
  EXPECT_LT(stats.median_deg, 5.0);
}

TEST(DepthNormals, FullFrameMatchesPerPixelEstimates) {
  ts::Scene scene;
  scene.planes.push_back({Eigen::Vector3d(0, 0, -1), 3.0});  // wall at 3 m
  scene.spheres.push_back({Eigen::Vector3d(0.2, 0.0, 2.0), 0.3});
  const PinholeCamera camera = ts::DefaultCamera();
  const ts::Rendered rendered = ts::Render(scene, camera, {});
  OrganizedPoints points;
  points.Compute(rendered.depth, 0.001, camera);
  NormalEstimator estimator;
  Image<Eigen::Vector3f> all;
  estimator.ComputeAll(points, &all);
  std::vector<Eigen::Vector2i> pixels;
  for (int y = 0; y < camera.height; y += 7) {
    for (int x = 0; x < camera.width; x += 5) pixels.emplace_back(x, y);
  }
  std::vector<Eigen::Vector3f> some;
  estimator.ComputeAt(points, pixels, &some);
  ASSERT_EQ(some.size(), pixels.size());
  int compared = 0;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector3f& full = all(pixels[i].x(), pixels[i].y());
    ASSERT_EQ(full.isZero(), some[i].isZero()) << pixels[i].transpose();
    if (full.isZero()) continue;
    // Float round-off of two summation orders over ~50 points of ~2 m.
    EXPECT_LT(ts::AngleBetween(full, some[i]), 0.05 * kDegree) << pixels[i].transpose();
    ++compared;
  }
  EXPECT_GT(compared, 8000);
}

TEST(DepthNormals, DoNotMixForegroundAndBackground) {
  // A frontal box face at 1.5 m in front of a wall at 2.5 m: a 2 cm-step staircase would tilt
  // any normal that averaged across the edge by tens of degrees.
  ts::Scene scene;
  scene.planes.push_back({Eigen::Vector3d(0, 0, -1), 2.5});
  scene.boxes.push_back(
      {Eigen::Vector3d(0, 0, 1.7), Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.3, 0.3, 0.2)});
  const PinholeCamera camera = ts::DefaultCamera();
  const ts::Rendered rendered = ts::Render(scene, camera, {});
  OrganizedPoints points;
  points.Compute(rendered.depth, 0.001, camera);
  NormalEstimator estimator;
  Image<Eigen::Vector3f> normals;
  estimator.ComputeAll(points, &normals);
  const int box = ts::BoxId(scene, 0);
  const Eigen::Vector3f towards_camera(0, 0, -1);
  int edge_pixels = 0;
  for (int y = 1; y < camera.height - 1; ++y) {
    for (int x = 1; x < camera.width - 1; ++x) {
      const bool on_edge = rendered.object(x, y) != rendered.object(x - 1, y) ||
                           rendered.object(x, y) != rendered.object(x + 1, y) ||
                           rendered.object(x, y) != rendered.object(x, y - 1) ||
                           rendered.object(x, y) != rendered.object(x, y + 1);
      if (!on_edge || normals(x, y).isZero()) continue;
      ++edge_pixels;
      // Both sides are frontal planes; millimetre rounding alone tilts a normal by < 3 deg.
      EXPECT_LT(ts::AngleBetween(normals(x, y), towards_camera), 3.0 * kDegree)
          << x << "," << y << " object " << rendered.object(x, y) << " (box " << box << ")";
    }
  }
  EXPECT_GT(edge_pixels, 1000);
}

TEST(DepthNormals, FaceTheCameraAndAreUnit) {
  ts::Scene scene;
  scene.spheres.push_back({Eigen::Vector3d(0.0, 0.0, 1.5), 0.4});
  const PinholeCamera camera = ts::DefaultCamera();
  const ts::Rendered rendered = ts::Render(scene, camera, {});
  OrganizedPoints points;
  points.Compute(rendered.depth, 0.001, camera);
  NormalEstimator estimator;
  Image<Eigen::Vector3f> normals;
  estimator.ComputeAll(points, &normals);
  int count = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      if (normals(x, y).isZero()) continue;
      ++count;
      EXPECT_LT(normals(x, y).dot(points.points()(x, y)), 0.0f);
      EXPECT_NEAR(normals(x, y).norm(), 1.0f, 1e-5f);
    }
  }
  EXPECT_GT(count, 40000);
}

TEST(DepthNormals, MissingDataAndIsolatedPixelsGiveNoNormal) {
  PinholeCamera camera;
  camera.width = 32;
  camera.height = 24;
  Image<std::uint16_t> depth(camera.width, camera.height, 2000);
  depth(10, 10) = 0;                                            // a hole
  for (int y = 0; y < camera.height; ++y) depth(20, y) = 1000;  // a one-pixel-wide strip
  OrganizedPoints points;
  points.Compute(depth, 0.001, camera);
  const NormalEstimator estimator;
  EXPECT_TRUE(estimator.NormalAt(points, 10, 10).isZero());
  EXPECT_TRUE(estimator.NormalAt(points, 20, 12).isZero());  // a line fits no plane
  EXPECT_TRUE(estimator.NormalAt(points, -1, 12).isZero());  // outside the image
  EXPECT_LT(ts::AngleBetween(estimator.NormalAt(points, 11, 10), Eigen::Vector3f(0, 0, -1)), 1e-4);
}

}  // namespace
}  // namespace bodies
