#include "vision/mesh_silhouette.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include <Eigen/LU>

#include "core/error.h"

namespace bodies {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

struct Render {
  std::vector<Eigen::Vector2f> vertices;  // pixel positions
  std::vector<Eigen::Vector3i> triangles;
  Image<std::int32_t> ids;
  Image<Eigen::Vector2f> barycentrics;
};

// Rasterizes pixel centres by hand: the first triangle whose barycentrics are all >= 0.
void Rasterize(int width, int height, Render* render) {
  render->ids.Resize(width, height, -1);
  render->barycentrics.Resize(width, height, Eigen::Vector2f::Zero());
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const Eigen::Vector2f p(static_cast<float>(x), static_cast<float>(y));
      for (std::size_t t = 0; t < render->triangles.size(); ++t) {
        const Eigen::Vector3i& tri = render->triangles[t];
        const Eigen::Vector2f a = render->vertices[tri[0]], b = render->vertices[tri[1]],
                              c = render->vertices[tri[2]];
        Eigen::Matrix2f m;
        m << a - c, b - c;
        const Eigen::Vector2f w = m.inverse() * (p - c);
        if (w.x() < 0 || w.y() < 0 || w.x() + w.y() > 1) continue;
        render->ids(x, y) = static_cast<std::int32_t>(t);
        render->barycentrics(x, y) = w;
        break;
      }
    }
  }
}

double Angle2d(const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
  return std::acos(std::clamp(static_cast<double>(a.normalized().dot(b.normalized())), -1.0, 1.0));
}

TEST(MeshSilhouette, DiscFanShowsEveryRimVertexWithRadialNormals) {
  constexpr int kRim = 16;
  const Eigen::Vector2f centre(80.3f, 60.6f);
  constexpr float kRadius = 45.0f;
  Render render;
  render.vertices.push_back(centre);
  for (int i = 0; i < kRim; ++i) {
    const double a = 2.0 * std::numbers::pi * i / kRim;
    render.vertices.push_back(centre + kRadius * Eigen::Vector2f(std::cos(a), std::sin(a)));
    render.triangles.emplace_back(0, 1 + i, 1 + (i + 1) % kRim);
  }
  Rasterize(160, 120, &render);
  MeshSilhouetteExtractor extractor;
  std::vector<SilhouetteVertex> silhouette;
  extractor.Extract(render.ids, render.barycentrics, render.triangles, &silhouette);
  std::set<int> seen;
  double worst_deg = 0.0;
  for (const SilhouetteVertex& v : silhouette) {
    EXPECT_TRUE(seen.insert(v.vertex).second) << "vertex " << v.vertex << " twice";
    EXPECT_NE(v.vertex, 0) << "the centre is not on the silhouette";
    EXPECT_LT((v.pixel - render.vertices[v.vertex]).norm(), 0.35f * kRadius);
    worst_deg =
        std::max(worst_deg, Angle2d(v.normal, render.vertices[v.vertex] - centre) / kDegree);
  }
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(kRim));
  // The normal is the mean over the pixels nearest the vertex, which span +-11 degrees of rim.
  EXPECT_LT(worst_deg, 5.0);
}

TEST(MeshSilhouette, SquareOfTwoTrianglesShowsItsFourCornersWithDiagonalNormals) {
  Render render;
  render.vertices = {{20.2f, 15.3f}, {60.7f, 15.3f}, {60.7f, 55.8f}, {20.2f, 55.8f}};
  render.triangles = {{0, 1, 2}, {0, 2, 3}};
  Rasterize(80, 70, &render);
  MeshSilhouetteExtractor extractor;
  std::vector<SilhouetteVertex> silhouette;
  extractor.Extract(render.ids, render.barycentrics, render.triangles, &silhouette);
  ASSERT_EQ(silhouette.size(), 4u);
  const Eigen::Vector2f middle(40.45f, 35.55f);
  for (const SilhouetteVertex& v : silhouette) {
    // By symmetry the pixels nearest a corner average to the diagonal direction.
    EXPECT_LT(Angle2d(v.normal, render.vertices[v.vertex] - middle), 3.0 * kDegree) << v.vertex;
  }
}

TEST(MeshSilhouette, ReusesItsOutputAcrossFrames) {
  Render render;
  render.vertices = {{10.0f, 10.0f}, {30.0f, 10.0f}, {10.0f, 30.0f}};
  render.triangles = {{0, 1, 2}};
  Rasterize(40, 40, &render);
  MeshSilhouetteExtractor extractor;
  std::vector<SilhouetteVertex> first, second;
  extractor.Extract(render.ids, render.barycentrics, render.triangles, &first);
  extractor.Extract(render.ids, render.barycentrics, render.triangles, &second);
  ASSERT_EQ(first.size(), 3u);
  ASSERT_EQ(second.size(), first.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(first[i].vertex, second[i].vertex);
    EXPECT_EQ(first[i].pixel, second[i].pixel);
  }
}

TEST(MeshSilhouette, RejectsATriangleIdOutOfRange) {
  Image<std::int32_t> ids(8, 8, -1);
  ids(3, 3) = 5;
  const Image<Eigen::Vector2f> barycentrics(8, 8, Eigen::Vector2f::Zero());
  const std::vector<Eigen::Vector3i> triangles = {{0, 1, 2}};
  MeshSilhouetteExtractor extractor;
  std::vector<SilhouetteVertex> silhouette;
  try {
    extractor.Extract(ids, barycentrics, triangles, &silhouette);
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("triangle id 5 at pixel 3,3"), std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace bodies
