#include "sim/kinect_noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "core/error.h"
#include "sim/scene.h"

namespace bodies {
namespace {

// A small camera keeps the tests fast; the sensor model's own focal length (disparity) does not
// depend on it.
PinholeCamera TestCamera() {
  PinholeCamera camera;
  camera.width = 320;
  camera.height = 240;
  camera.fx = camera.fy = 285.0;
  camera.cx = 159.5;
  camera.cy = 119.5;
  return camera;
}

KinectNoiseOptions AllOff() {
  KinectNoiseOptions o;
  o.edge_bleeding = o.lateral_noise = o.axial_noise = o.quantization = false;
  o.grazing_dropout = o.projector_shadows = o.range_limits = o.random_holes = false;
  return o;
}

// Geometry given directly in the camera frame (camera_from_world = identity).
struct Frame {
  std::vector<SceneObject> objects;
  RenderBuffers ideal;
  void Render(const PinholeCamera& camera) {
    std::vector<MeshView> views;
    for (const SceneObject& o : objects) {
      MeshView view = o.View();
      view.cull_back_faces = false;
      views.push_back(view);
    }
    RasterizerOptions options;
    options.render_normals = true;
    Rasterizer(options).Render(camera, Eigen::Isometry3d::Identity(), views, ideal);
  }
};

// A wall facing the camera at depth z, wider than the view.
SceneObject Wall(double z) {
  SceneObject wall;
  wall.vertices = {-10, -10, z, 10, -10, z, 10, 10, z, -10, 10, z};
  wall.triangles = {{0, 1, 2}, {0, 2, 3}};
  wall.object_id = 2;
  return wall;
}

// Mean and standard deviation of the non-zero pixels of a central window.
std::pair<double, double> CentralStats(const Image<std::uint16_t>& mm,
                                       std::vector<int>* values = nullptr) {
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int y = mm.height() / 4; y < 3 * mm.height() / 4; ++y) {
    for (int x = mm.width() / 4; x < 3 * mm.width() / 4; ++x) {
      if (mm(x, y) == 0) continue;
      sum += mm(x, y);
      sum2 += static_cast<double>(mm(x, y)) * mm(x, y);
      ++n;
      if (values != nullptr) values->push_back(mm(x, y));
    }
  }
  const double mean = sum / n;
  return {mean / 1000, std::sqrt(std::max(0.0, sum2 / n - mean * mean)) / 1000};
}

class FlatWall : public ::testing::TestWithParam<double> {};

TEST_P(FlatWall, AxialNoiseSigmaMatchesTheModel) {
  const double z = GetParam();
  const PinholeCamera camera = TestCamera();
  Frame frame;
  frame.objects = {Wall(z)};
  frame.Render(camera);
  KinectNoiseOptions options = AllOff();
  options.axial_noise = true;
  KinectNoise noise(options);
  Image<std::uint16_t> mm;
  noise.Apply(frame.ideal, camera, 7, mm);
  const auto [mean, sigma] = CentralStats(mm);
  // Facing wall: theta is at most ~15 degrees off-axis, below the angle term's 60 degrees.
  // Millimetre rounding adds a variance of 1/12 mm^2.
  const double predicted = std::hypot(KinectAxialSigma(options, z, 0.0), 0.001 / std::sqrt(12.0));
  EXPECT_NEAR(sigma, predicted, 0.15 * predicted);
  EXPECT_NEAR(mean, z, 3 * predicted / 100);  // 38400 samples: the mean is unbiased
}

TEST_P(FlatWall, QuantizationStepAndTotalSigmaMatchTheModel) {
  const double z = GetParam();
  const PinholeCamera camera = TestCamera();
  Frame frame;
  frame.objects = {Wall(z)};
  frame.Render(camera);
  KinectNoiseOptions options = AllOff();
  options.axial_noise = true;
  options.quantization = true;
  KinectNoise noise(options);
  Image<std::uint16_t> mm;
  noise.Apply(frame.ideal, camera, 11, mm);
  std::vector<int> values;
  const auto [mean, sigma] = CentralStats(mm, &values);
  // The noise spreads the wall over a few disparity levels; their mean spacing is the step.
  const std::set<int> levels(values.begin(), values.end());
  ASSERT_GE(levels.size(), 3u);
  const double step = (*levels.rbegin() - *levels.begin()) / 1000.0 / (levels.size() - 1);
  const double predicted_step = KinectDepthStep(options, z);
  EXPECT_NEAR(step, predicted_step, 0.15 * predicted_step);
  EXPECT_NEAR(predicted_step, z * z / 348, 0.01 * predicted_step);  // DESIGN.md: 11 mm at 2 m
  // Quantizing adds step^2 / 12 to the variance (Sheppard), rounding to mm 1/12 mm^2.
  const double predicted_sigma = std::sqrt(std::pow(KinectAxialSigma(options, z, 0.0), 2) +
                                           predicted_step * predicted_step / 12 + 1e-6 / 12);
  EXPECT_NEAR(sigma, predicted_sigma, 0.15 * predicted_sigma);
  EXPECT_NEAR(mean, z, 0.15 * predicted_step);
}

INSTANTIATE_TEST_SUITE_P(Kinect, FlatWall, ::testing::Values(1.0, 2.0, 3.0));

// A 0.4 m box (front face at 1.5 m) in front of a wall at 2.5 m, straight ahead.
Frame BoxBeforeWall(const PinholeCamera& camera) {
  Frame frame;
  SceneObject box = MakeBox({0, -0.2, 1.5}, {0.4, 0.4, 0.001}, 0.0);
  frame.objects = {box, Wall(2.5)};
  frame.Render(camera);
  return frame;
}

TEST(KinectNoise, ProjectorShadowFallsLeftOfABoxWithTheWidthGeometryGives) {
  // The projector sits 7.5 cm to the camera's right (+x). Its ray past the box's left edge
  // reaches the wall farther left than the camera's ray past the same edge, so a strip of wall
  // just left of the box is seen but unlit: columns [u_edge - fx b (1/z_box - 1/z_wall), u_edge).
  // On the right the projector sees around the box's edge more than the camera does: no shadow.
  const PinholeCamera camera = TestCamera();
  const Frame frame = BoxBeforeWall(camera);
  KinectNoiseOptions options = AllOff();
  options.projector_shadows = true;
  KinectNoise noise(options);
  Image<std::uint16_t> mm;
  noise.Apply(frame.ideal, camera, 1, mm);
  const int y = static_cast<int>(camera.cy);
  int left_edge = -1, right_edge = -1;
  for (int x = 0; x < camera.width; ++x) {
    if (frame.ideal.object_id(x, y) == 1) {  // the box
      if (left_edge < 0) left_edge = x;
      right_edge = x;
    }
  }
  ASSERT_GT(left_edge, 20);
  int shadow_left = 0, shadow_right = 0, shadow_on_box = 0;
  for (int x = 0; x < camera.width; ++x) {
    if (mm(x, y) != 0) continue;
    if (x < left_edge)
      ++shadow_left;
    else if (x > right_edge)
      ++shadow_right;
    else
      ++shadow_on_box;
  }
  const double predicted = camera.fx * options.baseline_m * (1 / 1.5 - 1 / 2.5);  // 5.7 px
  EXPECT_NEAR(shadow_left, predicted, 1.0);
  EXPECT_EQ(shadow_right, 0);
  EXPECT_EQ(shadow_on_box, 0);
  // The shadow is the contiguous strip touching the box.
  for (int x = left_edge - static_cast<int>(predicted) + 1; x < left_edge; ++x)
    EXPECT_EQ(mm(x, y), 0);
}

TEST(KinectNoise, AllEffectsOffGivesTheIdealDepthInMillimetres) {
  const PinholeCamera camera = TestCamera();
  const Frame frame = BoxBeforeWall(camera);
  KinectNoise noise(AllOff());
  Image<std::uint16_t> mm;
  noise.Apply(frame.ideal, camera, 3, mm);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      ASSERT_EQ(mm(x, y),
                static_cast<std::uint16_t>(std::lround(frame.ideal.depth_m(x, y) * 1000)));
    }
  }
}

TEST(KinectNoise, SameSeedGivesIdenticalBytesAndAnotherSeedOtherNoise) {
  const PinholeCamera camera = TestCamera();
  const Frame frame = BoxBeforeWall(camera);
  KinectNoise noise;
  Image<std::uint16_t> a, b, c;
  noise.Apply(frame.ideal, camera, 5, a);
  noise.Apply(frame.ideal, camera, 5, b);
  noise.Apply(frame.ideal, camera, 6, c);
  int differ = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      ASSERT_EQ(a(x, y), b(x, y));
      differ += a(x, y) != c(x, y);
    }
  }
  EXPECT_GT(differ, camera.width * camera.height / 4);
}

// Counts pixels where two depth images differ, and the zeros of each.
struct Diff {
  int changed = 0, zeros_a = 0, zeros_b = 0;
};
Diff Compare(const Image<std::uint16_t>& a, const Image<std::uint16_t>& b) {
  Diff d;
  for (int y = 0; y < a.height(); ++y) {
    for (int x = 0; x < a.width(); ++x) {
      d.changed += a(x, y) != b(x, y);
      d.zeros_a += a(x, y) == 0;
      d.zeros_b += b(x, y) == 0;
    }
  }
  return d;
}

TEST(KinectNoise, EachSwitchTurnsItsOwnEffectOnAndOff) {
  const PinholeCamera camera = TestCamera();
  const Frame frame = BoxBeforeWall(camera);
  Image<std::uint16_t> ideal_mm, mm;
  KinectNoise(AllOff()).Apply(frame.ideal, camera, 9, ideal_mm);
  const int pixels = camera.width * camera.height;
  const auto with = [&](bool KinectNoiseOptions::*effect) {
    KinectNoiseOptions o = AllOff();
    o.*effect = true;
    KinectNoise(o).Apply(frame.ideal, camera, 9, mm);
    return Compare(ideal_mm, mm);
  };
  // Axial noise and quantization move (nearly) every pixel, and drop none.
  Diff d = with(&KinectNoiseOptions::axial_noise);
  EXPECT_GT(d.changed, pixels * 8 / 10);
  EXPECT_EQ(d.zeros_b, 0);
  d = with(&KinectNoiseOptions::quantization);
  EXPECT_GT(d.changed, pixels * 8 / 10);
  EXPECT_EQ(d.zeros_b, 0);
  // Lateral noise and bleeding only change pixels near the box's outline (perimeter ~ 4 x 76 px).
  d = with(&KinectNoiseOptions::lateral_noise);
  EXPECT_GT(d.changed, 100);
  EXPECT_LT(d.changed, 1500);
  d = with(&KinectNoiseOptions::edge_bleeding);
  EXPECT_GT(d.changed, 300);
  EXPECT_LT(d.changed, 1500);
  // Bleeding makes the box grow: changed pixels now read the box's depth.
  int box_grew = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) box_grew += mm(x, y) == 1500 && ideal_mm(x, y) == 2500;
  }
  EXPECT_EQ(box_grew, d.changed);
  // Holes and shadows only drop pixels.
  d = with(&KinectNoiseOptions::random_holes);
  EXPECT_EQ(d.changed, d.zeros_b);
  EXPECT_GT(d.zeros_b, 10);
  EXPECT_LT(d.zeros_b, 100);
  d = with(&KinectNoiseOptions::projector_shadows);
  EXPECT_EQ(d.changed, d.zeros_b);
  EXPECT_GT(d.zeros_b, 300);
  // The facing box and wall are neither grazing nor out of range.
  EXPECT_EQ(with(&KinectNoiseOptions::grazing_dropout).changed, 0);
  EXPECT_EQ(with(&KinectNoiseOptions::range_limits).changed, 0);
}

TEST(KinectNoise, RangeLimitsAndGrazingDropoutRemoveWhatTheyShould) {
  const PinholeCamera camera = TestCamera();
  // A floor 1 m below the camera (y down) reaching from 0.3 m to 12 m: near and far parts are out
  // of range, and far parts are seen at grazing angles.
  Frame frame;
  SceneObject floor;
  floor.vertices = {-10, 1, 0.3, 10, 1, 0.3, 10, 1, 12, -10, 1, 12};
  floor.triangles = {{0, 1, 2}, {0, 2, 3}};
  frame.objects = {floor};
  frame.Render(camera);
  KinectNoiseOptions options = AllOff();
  options.range_limits = true;
  Image<std::uint16_t> mm;
  KinectNoise(options).Apply(frame.ideal, camera, 1, mm);
  int in_range = 0, out_of_range = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const float z = frame.ideal.depth_m(x, y);
      if (z == 0) continue;
      const bool keep = z >= 0.5 && z <= 4.5;
      EXPECT_EQ(mm(x, y) != 0, keep) << "depth " << z;
      (keep ? in_range : out_of_range)++;
    }
  }
  EXPECT_GT(in_range, 1000);
  EXPECT_GT(out_of_range, 1000);
  options = AllOff();
  options.grazing_dropout = true;
  KinectNoise(options).Apply(frame.ideal, camera, 1, mm);
  int grazing = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      if (frame.ideal.depth_m(x, y) == 0) continue;
      // The floor's normal is -y: cos(theta) = |ray_y| / |ray|.
      const Eigen::Vector3d ray = camera.Unproject(x, y, 1.0).normalized();
      const double theta = std::acos(std::abs(ray.y()));
      if (std::abs(theta - options.max_incidence_rad) < 1e-3) continue;  // float normal rounding
      EXPECT_EQ(mm(x, y) == 0, theta > options.max_incidence_rad);
      grazing += theta > options.max_incidence_rad;
    }
  }
  EXPECT_GT(grazing, 1000);
}

TEST(KinectNoise, ModelFormulasMatchNguyenEtAl) {
  const KinectNoiseOptions o;
  EXPECT_NEAR(KinectAxialSigma(o, 2.0, 0.0), 0.0012 + 0.0019 * 1.6 * 1.6, 1e-15);
  const double theta = 70 * M_PI / 180;
  const double ratio = theta / (M_PI / 2 - theta);
  EXPECT_NEAR(KinectAxialSigma(o, 2.0, theta),
              0.0012 + 0.0019 * 2.56 + 0.0001 / std::sqrt(2.0) * ratio * ratio, 1e-15);
  EXPECT_NEAR(KinectLateralSigmaPx(o, theta), 0.8 + 0.035 * ratio, 1e-15);
  EXPECT_NEAR(KinectDepthStep(o, 2.0), 0.0115, 0.0002);  // 11 mm at 2 m
}

TEST(KinectNoise, BadOptionsAreInputErrors) {
  KinectNoiseOptions o;
  o.max_range_m = 0.2;  // below the minimum range
  EXPECT_THROW(KinectNoise{o}, InputError);
}

}  // namespace
}  // namespace bodies
