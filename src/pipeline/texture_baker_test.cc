#include "pipeline/texture_baker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "model/default_model.h"
#include "model/primitive_models.h"
#include "model/skinning.h"
#include "sim/rasterizer.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

// The test cylinder: MakeCylinderModel's defaults (radius 0.1 m, length 0.9 m), given a UV layout
// we know in closed form. The side is unwrapped to u in [0, 0.9] (angle phi = a + pi, so that the
// seam is at the back, a = pi) and v in [0.05, 0.95] (height); the caps are small discs at
// u = 0.95; the branch (when present) collapses to one UV point, so it owns no texel but still
// occludes in the z-buffer.
constexpr int kRings = 31;
constexpr int kSegments = 48;
constexpr double kRadius = 0.10;
constexpr double kLength = 0.90;
constexpr float kSideWidth = 0.9f;
constexpr float kSideBottom = 0.05f;
constexpr float kSideHeight = 0.9f;

BodyModel TexturedCylinder(bool with_branch) {
  CylinderModelOptions options;
  options.rings = kRings;
  options.segments = kSegments;
  options.radius_x_m = options.radius_z_m = kRadius;
  options.length_m = kLength;
  options.with_branch = with_branch;
  BodyModel model = MakeCylinderModel(options);
  const int ring_vertices = kRings * kSegments;
  const int bottom = ring_vertices;
  const int top = ring_vertices + 1;
  model.corner_uvs.clear();
  for (const Eigen::Vector3i& tri : model.triangles) {
    if (tri.maxCoeff() > top) {  // branch
      for (int k = 0; k < 3; ++k) model.corner_uvs.emplace_back(0.97f, 0.97f);
      continue;
    }
    const bool cap = (tri.array() >= bottom).any();
    if (cap) {
      const bool is_top = (tri.array() == top).any();
      const Eigen::Vector2f centre(0.95f, is_top ? 0.75f : 0.25f);
      for (int k = 0; k < 3; ++k) {
        if (tri[k] >= bottom) {
          model.corner_uvs.push_back(centre);
        } else {
          const double a = 2 * M_PI * (tri[k] % kSegments) / kSegments;
          model.corner_uvs.push_back(
              centre + 0.04f * Eigen::Vector2f(std::cos(a), std::sin(a)).cast<float>());
        }
      }
      continue;
    }
    double phi[3];
    for (int k = 0; k < 3; ++k) {
      phi[k] = 2 * M_PI * ((tri[k] % kSegments + kSegments / 2) % kSegments) / kSegments;
    }
    const bool across_seam =
        *std::max_element(phi, phi + 3) - *std::min_element(phi, phi + 3) > M_PI;
    for (int k = 0; k < 3; ++k) {
      if (across_seam && phi[k] < M_PI) phi[k] += 2 * M_PI;
      const double h = static_cast<double>(tri[k] / kSegments) / (kRings - 1);
      model.corner_uvs.emplace_back(static_cast<float>(kSideWidth * phi[k] / (2 * M_PI)),
                                    static_cast<float>(kSideBottom + kSideHeight * h));
    }
  }
  return model;
}

// Where a side texel lies on the cylinder: angle a about +Y from +X towards +Z, height fraction h.
struct SidePoint {
  double a = 0;
  double h = 0;
  bool on_side = false;
};
SidePoint SideOfTexel(int x, int y, int size) {
  const double u = (x + 0.5) / size;
  const double v = 1.0 - (y + 0.5) / size;
  SidePoint p;
  p.a = 2 * M_PI * u / kSideWidth - M_PI;
  p.h = (v - kSideBottom) / kSideHeight;
  p.on_side = u < kSideWidth && p.h >= 0 && p.h <= 1;
  return p;
}
// The pattern: a smooth colour of the rest-pose surface point, never black.
Eigen::Vector3d Pattern(const SidePoint& p) {
  return {40 + 180 * p.h, 128 + 60 * std::cos(p.a), 128 + 60 * std::sin(p.a)};
}
Image<Rgb8> PatternTexture(int size) {
  Image<Rgb8> texture(size, size, Rgb8{90, 90, 90});
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const SidePoint p = SideOfTexel(x, y, size);
      if (!p.on_side) continue;
      const Eigen::Vector3d c = Pattern(p);
      texture(x, y) = {static_cast<std::uint8_t>(std::lround(c[0])),
                       static_cast<std::uint8_t>(std::lround(c[1])),
                       static_cast<std::uint8_t>(std::lround(c[2]))};
    }
  }
  return texture;
}

// The cylinder 1.5 m in front of the camera, its axis along the camera's y, turned by `yaw` about
// its axis (root rotation, Euler YXZ: yaw first).
Eigen::VectorXd CylinderPose(const BodyModel& model, double yaw) {
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(model.pose_size());
  pose.head<3>() = Eigen::Vector3d(0, -kLength / 2, 1.5);
  pose[3] = yaw;
  return pose;
}

PinholeCamera TestCamera() { return PinholeCamera{}; }  // 640x480, Kinect v1 intrinsics

// RGB of the posed mesh, unshaded (ambient 1), textured or in one flat colour.
Image<Rgb8> RenderRgb(const Skinner& skinner, const PinholeCamera& camera,
                      const Image<Rgb8>* texture, Rgb8 colour = {200, 200, 200}) {
  Eigen::VectorXd vertices;
  skinner.PoseVertices(vertices);
  MeshView view;
  view.vertices = {vertices.data(), static_cast<std::size_t>(vertices.size())};
  view.triangles = skinner.model().triangles;
  view.colour = colour;
  if (texture != nullptr) {
    view.corner_uvs = skinner.model().corner_uvs;
    view.texture = texture;
  }
  RasterizerOptions options;
  options.render_rgb = true;
  options.ambient = 1.0;
  Rasterizer rasterizer(options);
  RenderBuffers buffers;
  rasterizer.Render(camera, Eigen::Isometry3d::Identity(), {&view, 1}, buffers);
  return buffers.rgb;
}

TextureBakerOptions SmallTexture() {
  TextureBakerOptions options;
  options.texture_size = 256;
  return options;
}

TEST(TextureBaker, BakedTexelsMatchThePatternOnObservedTexels) {
  const BodyModel model = TexturedCylinder(false);
  const Image<Rgb8> pattern = PatternTexture(256);
  TextureBaker baker(model, SmallTexture());
  Skinner skinner(model);
  const PinholeCamera camera = TestCamera();
  for (int view = 0; view < 4; ++view) {
    skinner.SetPose(CylinderPose(model, view * M_PI / 2));
    EXPECT_TRUE(baker.AddFrame(skinner, RenderRgb(skinner, camera, &pattern), camera));
  }
  const Image<Rgb8> texture = baker.Finish();
  const Image<std::uint8_t> mask = baker.ObservedMask();
  ASSERT_EQ(texture.width(), 256);
  ASSERT_EQ(mask.height(), 256);
  std::vector<double> errors;
  int side_texels = 0;
  for (int y = 0; y < 256; ++y) {
    for (int x = 0; x < 256; ++x) {
      const SidePoint p = SideOfTexel(x, y, 256);
      // Away from the chart border, where the texel centre may lie outside every UV triangle.
      if (!p.on_side || p.h < 0.01 || p.h > 0.99 || std::abs(std::abs(p.a) - M_PI) < 0.05) continue;
      ++side_texels;
      if (mask(x, y) == 0) continue;
      const Eigen::Vector3d expected = Pattern(p);
      for (int c = 0; c < 3; ++c) errors.push_back(std::abs(texture(x, y)[c] - expected[c]));
    }
  }
  // Four views 90 degrees apart see every side point within 45 degrees of a view (cos >= 0.7).
  EXPECT_GT(static_cast<double>(errors.size()) / 3, 0.99 * side_texels);
  std::sort(errors.begin(), errors.end());
  double mean = 0;
  for (double e : errors) mean += e;
  mean /= static_cast<double>(errors.size());
  // The renderer samples the nearest texel and the baker blends pixels ~1 texel wide: the pattern
  // changes by at most ~1.5 levels per texel, so errors stay within a couple of levels (measured:
  // mean 0.36, 99th percentile 1.4, max 2.1); a misplaced or flipped texel would be off by tens.
  EXPECT_LT(mean, 1.0);
  EXPECT_LT(errors[errors.size() * 99 / 100], 3.0);
  EXPECT_LT(errors.back(), 6.0);
  EXPECT_GT(baker.ObservedFraction(), 0.9);
  EXPECT_EQ(baker.frames_used(), 4);
}

TEST(TextureBaker, BackFacingAndOccludedTexelsGetNoColourFromAFrame) {
  const BodyModel model = TexturedCylinder(true);
  TextureBaker baker(model, SmallTexture());
  Skinner skinner(model);
  // Yaw +90 degrees turns +X (the branch) to -Z: the branch points at the camera and hides a disc
  // of the cylinder's front (a = 0) around half height.
  skinner.SetPose(CylinderPose(model, M_PI / 2));
  Eigen::VectorXd vertices;
  skinner.PoseVertices(vertices);
  const int branch_tip = model.num_vertices() - 1;
  ASSERT_LT(vertices[3 * branch_tip + 2], 1.5 - kRadius - 0.2) << "the branch must face the camera";
  const PinholeCamera camera = TestCamera();
  // A flat colour: only which texels get it matters here.
  baker.AddFrame(skinner, RenderRgb(skinner, camera, nullptr, {250, 10, 10}), camera);
  const Image<std::uint8_t> mask = baker.ObservedMask();
  auto observed_at = [&](double a, double h) {
    const double u = kSideWidth * (a + M_PI) / (2 * M_PI);
    const double v = kSideBottom + kSideHeight * h;
    return mask(static_cast<int>(u * 256), static_cast<int>((1 - v) * 256)) > 0;
  };
  const double branch_half_height = 0.5;
  const double dh = 0.02 / kLength;  // 2 cm, inside the branch's 4 cm radius
  EXPECT_FALSE(observed_at(0.0, branch_half_height)) << "occluded by the branch";
  EXPECT_FALSE(observed_at(0.1, branch_half_height + dh));
  EXPECT_FALSE(observed_at(-0.1, branch_half_height - dh));
  EXPECT_TRUE(observed_at(0.0, branch_half_height + 0.15)) << "front, below the branch";
  EXPECT_TRUE(observed_at(0.0, branch_half_height - 0.15)) << "front, above the branch";
  EXPECT_TRUE(observed_at(0.5, 0.2));
  EXPECT_FALSE(observed_at(M_PI - 0.3, 0.3)) << "back-facing";
  EXPECT_FALSE(observed_at(-M_PI + 0.3, 0.7)) << "back-facing";
  EXPECT_FALSE(observed_at(M_PI / 2 + 0.1, 0.5)) << "facing away, just past the silhouette";
  // Only the front half, less the hidden disc, is observed.
  EXPECT_GT(baker.ObservedFraction(), 0.25);
  EXPECT_LT(baker.ObservedFraction(), 0.5);
}

TEST(TextureBaker, UnseenTexelsAreFilledFromTheirChartNotBlack) {
  const BodyModel model = TexturedCylinder(false);
  const Image<Rgb8> pattern = PatternTexture(256);
  TextureBaker baker(model, SmallTexture());
  Skinner skinner(model);
  skinner.SetPose(CylinderPose(model, 0.0));
  const PinholeCamera camera = TestCamera();
  baker.AddFrame(skinner, RenderRgb(skinner, camera, &pattern), camera);
  const Image<Rgb8> texture = baker.Finish();
  const Image<std::uint8_t> mask = baker.ObservedMask();
  int unobserved_side = 0;
  int black = 0;
  for (int y = 0; y < 256; ++y) {
    for (int x = 0; x < 256; ++x) {
      const Rgb8& c = texture(x, y);
      if (c[0] < 20 && c[1] < 20 && c[2] < 20) ++black;
      const SidePoint p = SideOfTexel(x, y, 256);
      if (!p.on_side || mask(x, y) != 0) continue;
      ++unobserved_side;
      // Filled from the side chart's observed texels: red (height) is the pattern's, since the
      // fill spreads along the angle; green/blue stay inside the observed range.
      EXPECT_NEAR(c[0], Pattern(p)[0], 12.0) << x << "," << y;
      EXPECT_GE(c[1], 60);
      EXPECT_GE(c[2], 60);
    }
  }
  EXPECT_GT(unobserved_side, 256 * 256 / 4) << "one view leaves the back unobserved";
  EXPECT_EQ(black, 0) << "no texel, inside or outside the charts, stays black";
}

TEST(TextureBaker, ViewsAreWeightedByTheirForeshortening) {
  const BodyModel model = TexturedCylinder(false);
  TextureBaker baker(model, SmallTexture());
  Skinner skinner(model);
  const PinholeCamera camera = TestCamera();
  const double yaws[2] = {0.0, M_PI / 3};
  const Rgb8 colours[2] = {Rgb8{200, 0, 0}, Rgb8{0, 0, 200}};
  // The texel at angle a, half height, and its cosine in each view, from the posed geometry.
  const double a = -M_PI / 2 + 0.2;
  const int x = static_cast<int>(kSideWidth * (a + M_PI) / (2 * M_PI) * 256);
  const int y = static_cast<int>((1 - (kSideBottom + kSideHeight * 0.5)) * 256);
  const SidePoint p = SideOfTexel(x, y, 256);
  const Eigen::Vector3d normal_in_model(std::cos(p.a), 0, std::sin(p.a));
  const Eigen::Vector3d point_in_model =
      kRadius * normal_in_model + Eigen::Vector3d(0, p.h * kLength, 0);
  double cosine[2];
  for (int view = 0; view < 2; ++view) {
    skinner.SetPose(CylinderPose(model, yaws[view]));
    const Eigen::Matrix<double, 3, 4> camera_from_model = skinner.BoneTransform(0);
    const Eigen::Vector3d point =
        camera_from_model.leftCols<3>() * point_in_model + camera_from_model.col(3);
    const Eigen::Vector3d normal = camera_from_model.leftCols<3>() * normal_in_model;
    cosine[view] = -normal.dot(point.normalized());
    ASSERT_GT(cosine[view], 0.2);
    baker.AddFrame(skinner, RenderRgb(skinner, camera, nullptr, colours[view]), camera);
  }
  ASSERT_GT(std::abs(cosine[0] - cosine[1]), 0.3) << "the two views must differ";
  const Image<Rgb8> texture = baker.Finish();
  ASSERT_GT(baker.ObservedMask()(x, y), 0);
  const double total = cosine[0] + cosine[1];
  // Interpolated normals on the 48-sided mesh are within ~1 degree of the circle's: 2 levels.
  EXPECT_NEAR(texture(x, y)[0], 200 * cosine[0] / total, 2.5);
  EXPECT_NEAR(texture(x, y)[2], 200 * cosine[1] / total, 2.5);
  EXPECT_EQ(texture(x, y)[1], 0);
}

TEST(TextureBaker, FrameStrideSkipsFrames) {
  const BodyModel model = TexturedCylinder(false);
  TextureBakerOptions options = SmallTexture();
  options.frame_stride = 3;
  TextureBaker baker(model, options);
  Skinner skinner(model);
  skinner.SetPose(CylinderPose(model, 0.0));
  const PinholeCamera camera = TestCamera();
  const Image<Rgb8> rgb = RenderRgb(skinner, camera, nullptr);
  std::vector<bool> used;
  for (int i = 0; i < 7; ++i) used.push_back(baker.AddFrame(skinner, rgb, camera));
  EXPECT_EQ(used, (std::vector<bool>{true, false, false, true, false, false, true}));
  EXPECT_EQ(baker.frames_used(), 3);
}

TEST(TextureBaker, DefaultModelWithOverlappingChartsBakesAFlatColourFlat) {
  const BodyModel& model = DefaultBodyModel();
  TextureBaker baker(model, SmallTexture());
  Skinner skinner(model);
  // Upright in the camera (model Y up -> camera -y), facing it (model +Z -> camera -Z): a half
  // turn about X, with the root 2.5 m in front of the camera.
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(model.pose_size());
  pose[4] = M_PI;
  pose.head<3>() = Eigen::Vector3d(0, 0, 2.5) - skinner.rest_joints().head<3>();
  skinner.SetPose(pose);
  const PinholeCamera camera = TestCamera();
  baker.AddFrame(skinner, RenderRgb(skinner, camera, nullptr, {180, 140, 110}), camera);
  const Image<Rgb8> texture = baker.Finish();
  const double fraction = baker.ObservedFraction();
  EXPECT_GT(fraction, 0.2) << "the front of the body";
  EXPECT_LT(fraction, 0.8) << "not the back";
  // Depth-consistent sampling never mixes in the black background, and the fill copies observed
  // colours: every texel of the texture is the flat colour.
  int off = 0;
  for (std::size_t i = 0; i < texture.size(); ++i) {
    const Rgb8& c = texture.data()[i];
    if (std::abs(c[0] - 180) > 1 || std::abs(c[1] - 140) > 1 || std::abs(c[2] - 110) > 1) ++off;
  }
  EXPECT_EQ(off, 0);
}

TEST(TextureBaker, WritesTexturePngBesideTheTexturedObj) {
  const testing::TempFolder folder;
  const BodyModel model = TexturedCylinder(false);
  const Image<Rgb8> texture = PatternTexture(64);
  WriteTexturedObj(folder.File("body.obj"), model, model.vertex_mean, texture);
  const cv::Mat png = cv::imread(folder.File("texture.png"), cv::IMREAD_COLOR);
  ASSERT_EQ(png.cols, 64);
  ASSERT_EQ(png.rows, 64);
  int mismatches = 0;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      const cv::Vec3b bgr = png.at<cv::Vec3b>(y, x);
      if (bgr[2] != texture(x, y)[0] || bgr[1] != texture(x, y)[1] || bgr[0] != texture(x, y)[2]) {
        ++mismatches;
      }
    }
  }
  EXPECT_EQ(mismatches, 0);
  std::ifstream mtl(folder.File("body.mtl"));
  std::stringstream mtl_text;
  mtl_text << mtl.rdbuf();
  EXPECT_NE(mtl_text.str().find("map_Kd texture.png"), std::string::npos);
  std::ifstream obj(folder.File("body.obj"));
  std::stringstream obj_text;
  obj_text << obj.rdbuf();
  EXPECT_NE(obj_text.str().find("mtllib body.mtl"), std::string::npos);
  EXPECT_NE(obj_text.str().find("\nvt "), std::string::npos);
  EXPECT_EQ(folder.Entries(), 3);
}

TEST(TextureBaker, BadInputThrowsInputError) {
  const BodyModel no_uvs = MakeCylinderModel();
  EXPECT_THROW(TextureBaker{no_uvs}, InputError);
  const BodyModel model = TexturedCylinder(false);
  TextureBakerOptions options;
  options.texture_size = 4;
  EXPECT_THROW((TextureBaker{model, options}), InputError);
  options = SmallTexture();
  options.min_cosine = std::nan("");
  EXPECT_THROW((TextureBaker{model, options}), InputError);
  options = SmallTexture();
  options.frame_stride = 0;
  EXPECT_THROW((TextureBaker{model, options}), InputError);

  TextureBaker baker(model, SmallTexture());
  Skinner skinner(model);
  const PinholeCamera camera = TestCamera();
  const Image<Rgb8> wrong_size(320, 240);
  try {
    baker.AddFrame(skinner, wrong_size, camera);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("320x240"), std::string::npos) << e.what();
  }
  const testing::TempFolder folder;
  EXPECT_THROW(WriteTexturePng(folder.File("missing/texture.png"), PatternTexture(16)), InputError);
  EXPECT_THROW(WriteTexturePng(folder.File("empty.png"), Image<Rgb8>()), InputError);
}

}  // namespace
}  // namespace bodies
