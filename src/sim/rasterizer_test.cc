#include "sim/rasterizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/parallel.h"
#include "model/primitive_models.h"

namespace bodies {
namespace {

PinholeCamera SmallCamera() {
  PinholeCamera camera;
  camera.width = 64;
  camera.height = 48;
  camera.fx = 50;
  camera.fy = 50;
  camera.cx = 31.5;
  camera.cy = 23.5;
  return camera;
}

// A mesh whose vertices are the camera-frame points at depth z seen at the given pixels.
struct TestMesh {
  std::vector<double> vertices;
  std::vector<Eigen::Vector3i> triangles;
  MeshView View(std::int16_t object_id = 0) const {
    MeshView view;
    view.vertices = vertices;
    view.triangles = triangles;
    view.object_id = object_id;
    return view;
  }
  int Add(const Eigen::Vector3d& p) {
    vertices.insert(vertices.end(), {p.x(), p.y(), p.z()});
    return static_cast<int>(vertices.size() / 3) - 1;
  }
  int AddPixel(const PinholeCamera& camera, double u, double v, double z) {
    return Add(camera.Unproject(u, v, z));
  }
};

// Signed doubled area of (a, b, p): > 0 when p is on the inside side of edge a -> b for the
// orientation used below.
double Edge(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

TEST(Rasterizer, SingleTriangleCoversExactlyThePixelCentresInsideAtExactDepth) {
  const PinholeCamera camera = SmallCamera();
  // Corners on the 1/256 px grid, chosen so that no pixel centre is within 0.01 px of an edge:
  // then the exact answer is the brute-force inside test, with no fill-rule ties.
  const std::vector<Eigen::Vector2d> corners = {
      {2.93359375, 4.7734375}, {39.90234375, 10.1015625}, {13.22265625, 30.15234375}};
  const double z = 2.0;
  TestMesh mesh;
  for (const auto& c : corners) mesh.AddPixel(camera, c.x(), c.y(), z);
  mesh.triangles = {{0, 1, 2}};
  const MeshView view = mesh.View();
  Rasterizer rasterizer;
  RenderBuffers out;
  rasterizer.Render(camera, Eigen::Isometry3d::Identity(), {&view, 1}, out);

  const double area = Edge(corners[0], corners[1], corners[2]);
  int expected = 0;
  int covered = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Vector2d p(x, y);
      // Smallest signed distance to the three edge lines: > 0 inside, and near 0 only for
      // centres close to the outline.
      double distance = 1e9;
      for (int i = 0; i < 3; ++i) {
        const double e =
            Edge(corners[(i + 1) % 3], corners[(i + 2) % 3], p) / std::copysign(1.0, area);
        distance = std::min(distance, e / (corners[(i + 2) % 3] - corners[(i + 1) % 3]).norm());
      }
      ASSERT_GT(std::abs(distance), 0.01)
          << "test triangle passes too close to pixel " << x << "," << y;
      const bool inside = distance > 0;
      expected += inside;
      const bool drawn = out.triangle_id(x, y) == 0;
      covered += drawn;
      EXPECT_EQ(drawn, inside) << "pixel " << x << "," << y;
      if (drawn) {
        EXPECT_NEAR(out.depth_m(x, y), z, 1e-6);
        EXPECT_EQ(out.object_id(x, y), 0);
      } else {
        EXPECT_EQ(out.depth_m(x, y), 0.f);
        EXPECT_EQ(out.object_id(x, y), -1);
      }
    }
  }
  EXPECT_EQ(covered, expected);
  EXPECT_GT(expected, 300);  // the triangle is big enough for the test to mean something
}

TEST(Rasterizer, TiltedTriangleDepthAndBarycentricsReproduceThe3DPoint) {
  const PinholeCamera camera = SmallCamera();
  TestMesh mesh;
  const Eigen::Vector3d a(-0.8, -0.6, 1.2), b(0.9, -0.3, 3.5), c(-0.2, 0.9, 2.1);
  mesh.Add(a);
  mesh.Add(b);
  mesh.Add(c);
  mesh.triangles = {{0, 1, 2}};
  const MeshView view = mesh.View();
  Rasterizer rasterizer;
  RenderBuffers out;
  rasterizer.Render(camera, Eigen::Isometry3d::Identity(), {&view, 1}, out);
  const Eigen::Vector3d normal = (b - a).cross(c - a).normalized();
  int checked = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      if (out.triangle_id(x, y) != 0) continue;
      // Exact answer: the pixel's ray meets the triangle's plane.
      const Eigen::Vector3d ray = camera.Unproject(x, y, 1.0);
      const double z = normal.dot(a) / normal.dot(ray);
      EXPECT_NEAR(out.depth_m(x, y), z, 1e-6 * z);
      const Eigen::Vector2f& w = out.barycentric(x, y);
      const Eigen::Vector3d point = (1.0 - w.x() - w.y()) * a + w.x() * b + w.y() * c;
      EXPECT_LT((point - ray * z).norm(), 1e-5) << "pixel " << x << "," << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
}

// Counts how often each pixel is drawn when every triangle is rendered on its own.
std::vector<int> CoverageCounts(const PinholeCamera& camera, const TestMesh& mesh) {
  std::vector<int> count(static_cast<std::size_t>(camera.width) * camera.height, 0);
  Rasterizer rasterizer;
  RenderBuffers out;
  for (const Eigen::Vector3i& tri : mesh.triangles) {
    TestMesh one;
    one.vertices = mesh.vertices;
    one.triangles = {tri};
    const MeshView view = one.View();
    rasterizer.Render(camera, Eigen::Isometry3d::Identity(), {&view, 1}, out);
    for (int y = 0; y < camera.height; ++y) {
      for (int x = 0; x < camera.width; ++x)
        count[y * camera.width + x] += out.triangle_id(x, y) >= 0;
    }
  }
  return count;
}

TEST(Rasterizer, SharedEdgesThroughPixelCentresAreDrawnExactlyOnce) {
  const PinholeCamera camera = SmallCamera();
  // A 6 x 5 grid of quads over the pixel-aligned square [8, 56] x [6, 41]; every vertex lies on a
  // pixel centre and interior vertices are jittered by whole pixels, so many edges (horizontal,
  // vertical and diagonal) pass exactly through pixel centres: only the fill rule decides them.
  const int nx = 6;
  const int ny = 5;
  const double x0 = 8, x1 = 56, y0 = 6, y1 = 41;
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> jitter(-2, 2);
  TestMesh mesh;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      double u = x0 + (x1 - x0) * i / nx;
      double v = y0 + (y1 - y0) * j / ny;
      if (i > 0 && i < nx && j > 0 && j < ny) {
        u = std::round(u) + jitter(rng);
        v = std::round(v) + jitter(rng);
      }
      mesh.AddPixel(camera, std::round(u), std::round(v), 1.5 + 0.01 * i);
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i;
      const int b = a + 1, c = a + nx + 2, d = a + nx + 1;
      // Alternate diagonals, and both windings, so every edge direction meets the rule.
      if ((i + j) % 2 == 0) {
        mesh.triangles.push_back({a, b, c});
        mesh.triangles.push_back({a, d, c});
      } else {
        mesh.triangles.push_back({a, b, d});
        mesh.triangles.push_back({b, c, d});
      }
    }
  }
  const std::vector<int> count = CoverageCounts(camera, mesh);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      // Top-left rule on the pixel-aligned outer square: left and top rows in, right and bottom
      // out.
      const bool inside = x >= x0 && x < x1 && y >= y0 && y < y1;
      EXPECT_EQ(count[y * camera.width + x], inside ? 1 : 0) << "pixel " << x << "," << y;
    }
  }
}

TEST(Rasterizer, RandomFanHasNoCracksOrDoubleCoverage) {
  const PinholeCamera camera = SmallCamera();
  // A fan around an off-grid centre with 17 spokes at random sub-pixel positions.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> radius(12.0, 21.0);
  const Eigen::Vector2d centre(31.37, 23.81);
  TestMesh mesh;
  mesh.AddPixel(camera, centre.x(), centre.y(), 2.0);
  const int spokes = 17;
  std::vector<Eigen::Vector2d> rim;
  for (int k = 0; k < spokes; ++k) {
    const double angle = 2 * M_PI * k / spokes;
    rim.push_back(centre + radius(rng) * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
    mesh.AddPixel(camera, rim.back().x(), rim.back().y(), 2.0 + 0.05 * k);
  }
  for (int k = 0; k < spokes; ++k) mesh.triangles.push_back({0, 1 + k, 1 + (k + 1) % spokes});
  const std::vector<int> count = CoverageCounts(camera, mesh);
  int interior = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const int c = count[y * camera.width + x];
      EXPECT_LE(c, 1) << "pixel " << x << "," << y << " drawn twice";
      // Pixels well inside the fan's outline (star-shaped around the centre) must be drawn:
      // inside one fan triangle (spokes included, they are shared) and 0.05 px from its rim edge.
      const Eigen::Vector2d p(x, y);
      bool deep_inside = false;
      for (int k = 0; k < spokes; ++k) {
        const Eigen::Vector2d& a = rim[k];
        const Eigen::Vector2d& b = rim[(k + 1) % spokes];
        const double sign = Edge(centre, a, b) > 0 ? 1.0 : -1.0;
        const bool within_spokes = sign * Edge(centre, a, p) >= 0 && sign * Edge(b, centre, p) >= 0;
        const double rim_distance = sign * Edge(a, b, p) / (b - a).norm();
        deep_inside = deep_inside || (within_spokes && rim_distance > 0.05);
      }
      if (deep_inside) {
        EXPECT_EQ(c, 1) << "crack at pixel " << x << "," << y;
        ++interior;
      }
    }
  }
  EXPECT_GT(interior, 600);
}

TEST(Rasterizer, NearerMeshWinsAndObjectIdsNameTheMesh) {
  const PinholeCamera camera = SmallCamera();
  TestMesh back;  // a full-frame quad at 3 m
  back.AddPixel(camera, -1, -1, 3.0);
  back.AddPixel(camera, 65, -1, 3.0);
  back.AddPixel(camera, 65, 49, 3.0);
  back.AddPixel(camera, -1, 49, 3.0);
  back.triangles = {{0, 1, 2}, {0, 2, 3}};
  TestMesh front;  // a small quad at 1 m over pixels [10, 20) x [10, 20)
  front.AddPixel(camera, 10, 10, 1.0);
  front.AddPixel(camera, 20, 10, 1.0);
  front.AddPixel(camera, 20, 20, 1.0);
  front.AddPixel(camera, 10, 20, 1.0);
  front.triangles = {{0, 1, 2}, {0, 2, 3}};
  // The front mesh is drawn first: the result must not depend on draw order.
  const std::vector<MeshView> views = {front.View(0), back.View(3)};
  Rasterizer rasterizer;
  RenderBuffers out;
  rasterizer.Render(camera, Eigen::Isometry3d::Identity(), views, out);
  int front_pixels = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const bool in_front = x >= 10 && x < 20 && y >= 10 && y < 20;
      front_pixels += in_front;
      EXPECT_EQ(out.object_id(x, y), in_front ? 0 : 3);
      EXPECT_NEAR(out.depth_m(x, y), in_front ? 1.0 : 3.0, 1e-6);
    }
  }
  EXPECT_EQ(front_pixels, 100);
}

TEST(Rasterizer, FloorUnderTheCameraIsClippedAtTheNearPlaneNotDropped) {
  const PinholeCamera camera = SmallCamera();
  // A floor 1.2 m below the camera (y down: y = +1.2), from 5 m behind to 20 m ahead: both
  // triangles cross the near plane.
  TestMesh floor;
  floor.Add({-10, 1.2, -5});
  floor.Add({10, 1.2, -5});
  floor.Add({10, 1.2, 20});
  floor.Add({-10, 1.2, 20});
  floor.triangles = {{0, 2, 1}, {0, 3, 2}};
  const MeshView view = floor.View();
  RasterizerOptions options;
  options.render_normals = true;
  Rasterizer rasterizer(options);
  RenderBuffers out;
  rasterizer.Render(camera, Eigen::Isometry3d::Identity(), {&view, 1}, out);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Vector3d ray = camera.Unproject(x, y, 1.0);
      const double z = ray.y() > 0 ? 1.2 / ray.y() : 0.0;
      const bool visible = z > 0 && z < 20 && std::abs(ray.x() * z) < 10;
      if (!visible) {
        EXPECT_EQ(out.depth_m(x, y), 0.f);
        continue;
      }
      EXPECT_NEAR(out.depth_m(x, y), z, 1e-5 * z) << "pixel " << x << "," << y;
      // The point from the barycentrics lies on the floor (y = 1.2).
      const int t = out.triangle_id(x, y);
      ASSERT_GE(t, 0);
      const Eigen::Vector2f& w = out.barycentric(x, y);
      const auto corner = [&](int k) {
        const int i = floor.triangles[t][k];
        return Eigen::Vector3d(floor.vertices[3 * i], floor.vertices[3 * i + 1],
                               floor.vertices[3 * i + 2]);
      };
      const Eigen::Vector3d p =
          (1.0 - w.x() - w.y()) * corner(0) + w.x() * corner(1) + w.y() * corner(2);
      EXPECT_LT((p - ray * z).norm(), 1e-4 * z);
      EXPECT_NEAR(out.normal(x, y).y(), -1.f, 1e-6);  // facing the camera, which is above
    }
  }
}

TEST(Rasterizer, BackFaceCullingDropsOnlyTrianglesFacingAway) {
  const PinholeCamera camera = SmallCamera();
  TestMesh mesh;
  // Counter-clockwise seen from the camera (x right, y up in the viewer's eyes = -y here).
  mesh.AddPixel(camera, 5, 40, 2.0);
  mesh.AddPixel(camera, 25, 40, 2.0);
  mesh.AddPixel(camera, 5, 10, 2.0);
  mesh.AddPixel(camera, 35, 40, 2.0);
  mesh.AddPixel(camera, 55, 40, 2.0);
  mesh.AddPixel(camera, 55, 10, 2.0);
  mesh.triangles = {{0, 1, 2}, {3, 5, 4}};  // the first faces the camera, the second away
  MeshView view = mesh.View();
  view.cull_back_faces = true;
  Rasterizer rasterizer;
  RenderBuffers out;
  rasterizer.Render(camera, Eigen::Isometry3d::Identity(), {&view, 1}, out);
  EXPECT_EQ(out.triangle_id(10, 35), 0);
  EXPECT_EQ(out.triangle_id(50, 35), -1);
  view.cull_back_faces = false;
  rasterizer.Render(camera, Eigen::Isometry3d::Identity(), {&view, 1}, out);
  EXPECT_EQ(out.triangle_id(50, 35), 1);
}

TEST(Rasterizer, TextureIsSampledWithCornerUvs) {
  const PinholeCamera camera = SmallCamera();
  TestMesh mesh;
  mesh.AddPixel(camera, 0, 0, 2.0);
  mesh.AddPixel(camera, 64, 0, 2.0);
  mesh.AddPixel(camera, 64, 48, 2.0);
  mesh.AddPixel(camera, 0, 48, 2.0);
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  // UV u runs left to right across the image, v up; texture: left half red, right half green.
  const std::vector<Eigen::Vector2f> uvs = {{0, 1}, {1, 1}, {1, 0}, {0, 1}, {1, 0}, {0, 0}};
  Image<Rgb8> texture(2, 1);
  texture(0, 0) = {255, 0, 0};
  texture(1, 0) = {0, 255, 0};
  MeshView view = mesh.View();
  view.corner_uvs = uvs;
  view.texture = &texture;
  RasterizerOptions options;
  options.render_rgb = true;
  options.ambient = 1.0;  // no shading: the texel itself
  Rasterizer rasterizer(options);
  RenderBuffers out;
  rasterizer.Render(camera, Eigen::Isometry3d::Identity(), {&view, 1}, out);
  EXPECT_EQ(out.rgb(5, 5), (Rgb8{255, 0, 0}));
  EXPECT_EQ(out.rgb(5, 40), (Rgb8{255, 0, 0}));
  EXPECT_EQ(out.rgb(60, 5), (Rgb8{0, 255, 0}));
  EXPECT_EQ(out.rgb(60, 40), (Rgb8{0, 255, 0}));
}

TEST(Rasterizer, LambertShadingDarkensWithIncidence) {
  const PinholeCamera camera = SmallCamera();
  TestMesh mesh;  // a plane facing the camera, and one turned 60 degrees about the vertical
  mesh.Add({-0.8, -0.5, 2.0});
  mesh.Add({-0.1, -0.5, 2.0});
  mesh.Add({-0.1, 0.5, 2.0});
  const double c = std::cos(M_PI / 3), s = std::sin(M_PI / 3);
  mesh.Add({0.1, -0.5, 2.0});
  mesh.Add({0.1 + 0.7 * c, -0.5, 2.0 + 0.7 * s});
  mesh.Add({0.1 + 0.7 * c, 0.5, 2.0 + 0.7 * s});
  mesh.triangles = {{0, 1, 2}, {3, 4, 5}};
  MeshView view = mesh.View();
  view.colour = {200, 100, 40};
  RasterizerOptions options;
  options.render_rgb = true;
  options.ambient = 0.0;
  Rasterizer rasterizer(options);
  RenderBuffers out;
  rasterizer.Render(camera, Eigen::Isometry3d::Identity(), {&view, 1}, out);
  // Shade = cos(angle between the normal and the pixel's ray), the light being at the camera.
  const int xl = 26, xr = 38, y = 22;
  ASSERT_EQ(out.triangle_id(xl, y), 0);
  ASSERT_EQ(out.triangle_id(xr, y), 1);
  const double cos_left = std::abs(camera.Unproject(xl, y, 1.0).normalized().z());
  const Eigen::Vector3d n_right(-s, 0, c);
  const double cos_right = std::abs(camera.Unproject(xr, y, 1.0).normalized().dot(n_right));
  EXPECT_NEAR(out.rgb(xl, y)[0], 200 * cos_left, 0.6);
  EXPECT_NEAR(out.rgb(xr, y)[0], 200 * cos_right, 0.6);
  EXPECT_LT(out.rgb(xr, y)[0], out.rgb(xl, y)[0] * 0.7);
}

TEST(Rasterizer, ResultDoesNotDependOnThreadCount) {
  CylinderModelOptions cylinder;
  cylinder.rings = 60;
  cylinder.segments = 90;
  const BodyModel model = MakeCylinderModel(cylinder);
  const std::vector<double> vertices(model.vertex_mean.data(),
                                     model.vertex_mean.data() + model.vertex_mean.size());
  MeshView view;
  view.vertices = vertices;
  view.triangles = model.triangles;
  PinholeCamera camera;  // 640 x 480: big enough to run in parallel
  Eigen::Isometry3d camera_from_world = Eigen::Isometry3d::Identity();
  camera_from_world.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  camera_from_world.translation() = Eigen::Vector3d(0.02, 0.45, 1.2);
  RasterizerOptions options;
  options.render_normals = true;
  Rasterizer rasterizer(options);
  RenderBuffers many;
  RenderBuffers one;
  rasterizer.Render(camera, camera_from_world, {&view, 1}, many);
  {
    ThreadLimit limit(1);
    rasterizer.Render(camera, camera_from_world, {&view, 1}, one);
  }
  int drawn = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      ASSERT_EQ(many.depth_m(x, y), one.depth_m(x, y));
      ASSERT_EQ(many.triangle_id(x, y), one.triangle_id(x, y));
      drawn += many.triangle_id(x, y) >= 0;
    }
  }
  // The 0.2 m wide, 0.9 m tall cylinder at 1.2 m spans about 95 x 430 px.
  EXPECT_GT(drawn, 30000);
}

}  // namespace
}  // namespace bodies
