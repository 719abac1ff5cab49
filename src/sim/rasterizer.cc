#include "sim/rasterizer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/parallel.h"

namespace bodies {
namespace {

using Setup = Rasterizer::Setup;
using Vertex = Rasterizer::Vertex;

// Screen coordinates are snapped to 1/256 px. Edge functions are then exact integers, so two
// triangles sharing an edge evaluate it identically and the fill rule decides every pixel once.
constexpr int kSubpixelBits = 8;
constexpr double kSubpixelScale = 1 << kSubpixelBits;
// Corners farther off-screen than this are not representable with headroom in 32-bit fixed
// point (2^20 px * 2^8 = 2^28); such triangles are dropped. With near_m = 0.05 and fx = 570 a
// corner needs |X| > 90 m to get there.
constexpr double kGuardBandPx = 1 << 20;
// Vertices per mesh (or triangles) handed to one parallel task.
constexpr std::size_t kVertexGrain = 4096;
constexpr std::size_t kTriangleGrain = 2048;
constexpr float kFarDepth = std::numeric_limits<float>::infinity();

std::int32_t FloorDiv(std::int32_t a, std::int32_t b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}
std::int32_t CeilDiv(std::int32_t a, std::int32_t b) { return -FloorDiv(-a, b); }

// Corner data before setup: screen position, depth and barycentrics on the mesh triangle.
struct Corner {
  double u, v, z;
  std::array<float, 2> barycentric;
};

constexpr std::array<std::array<float, 2>, 3> kUnitCorners = {{{0.f, 0.f}, {1.f, 0.f}, {0.f, 1.f}}};

// Fixed-point setup of one screen triangle. Returns false when nothing of it can be drawn.
bool SetupTriangle(const std::array<Corner, 3>& c, bool cull_back_faces, int width, int height,
                   Setup& s) {
  for (const Corner& k : c) {
    if (!(std::abs(k.u) < kGuardBandPx && std::abs(k.v) < kGuardBandPx)) return false;
  }
  std::array<int, 3> order = {0, 1, 2};
  for (int i = 0; i < 3; ++i) {
    s.x[i] = static_cast<std::int32_t>(std::lround(c[i].u * kSubpixelScale));
    s.y[i] = static_cast<std::int32_t>(std::lround(c[i].v * kSubpixelScale));
  }
  std::int64_t area = static_cast<std::int64_t>(s.x[1] - s.x[0]) * (s.y[2] - s.y[0]) -
                      static_cast<std::int64_t>(s.y[1] - s.y[0]) * (s.x[2] - s.x[0]);
  if (area == 0) return false;
  // With y down, a triangle wound counter-clockwise seen from outside has negative area when it
  // faces the camera.
  if (cull_back_faces && area > 0) return false;
  if (area < 0) {
    std::swap(s.x[1], s.x[2]);
    std::swap(s.y[1], s.y[2]);
    std::swap(order[1], order[2]);
    area = -area;
  }
  const std::int32_t scale = 1 << kSubpixelBits;
  s.min_x = std::max(0, CeilDiv(std::min({s.x[0], s.x[1], s.x[2]}), scale));
  s.max_x = std::min(width - 1, FloorDiv(std::max({s.x[0], s.x[1], s.x[2]}), scale));
  s.min_y = std::max(0, CeilDiv(std::min({s.y[0], s.y[1], s.y[2]}), scale));
  s.max_y = std::min(height - 1, FloorDiv(std::max({s.y[0], s.y[1], s.y[2]}), scale));
  if (s.min_x > s.max_x || s.min_y > s.max_y) return false;
  for (int i = 0; i < 3; ++i) {
    // Edge i runs from corner i+1 to corner i+2; the inside is where its edge function is > 0.
    const int a = (i + 1) % 3;
    const int b = (i + 2) % 3;
    const std::int32_t dx = s.x[b] - s.x[a];
    const std::int32_t dy = s.y[b] - s.y[a];
    // Top-left rule (y down): a top edge is horizontal with the inside below it (dx > 0), a left
    // edge has the inside to its right (dy < 0). Pixels exactly on other edges belong to the
    // neighbour, so shared edges are neither cracked nor drawn twice.
    const bool top_left = dy < 0 || (dy == 0 && dx > 0);
    s.bias[i] = top_left ? 0 : -1;
    s.corner_barycentric[i] = c[order[i]].barycentric;
  }
  // The same edge functions in floating point on the exact corners, for interpolation only.
  const Corner& c0 = c[order[0]];
  const Corner& c1 = c[order[1]];
  const Corner& c2 = c[order[2]];
  const double area_exact = (c1.u - c0.u) * (c2.v - c0.v) - (c1.v - c0.v) * (c2.u - c0.u);
  const std::array<const Corner*, 3> k = {&c0, &c1, &c2};
  for (int i = 0; i < 3; ++i) {
    const Corner& from = *k[(i + 1) % 3];
    const Corner& to = *k[(i + 2) % 3];
    const double dx = to.u - from.u;
    const double dy = to.v - from.v;
    const double scale_i = 1.0 / (area_exact * k[i]->z);
    s.a[i] = -dy * scale_i;
    s.b[i] = dx * scale_i;
    s.c[i] = (dy * from.u - dx * from.v) * scale_i;
  }
  return true;
}

// Sutherland-Hodgman clip of a triangle against Z = near in the camera frame; the result is a
// convex polygon of up to 4 corners whose barycentrics interpolate linearly in 3D.
int ClipToNearPlane(const std::array<Eigen::Vector3d, 3>& p, double near_m,
                    std::array<Eigen::Vector3d, 4>& out_p,
                    std::array<std::array<float, 2>, 4>& out_b) {
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const bool in_i = p[i].z() >= near_m;
    const bool in_j = p[j].z() >= near_m;
    if (in_i) {
      out_p[n] = p[i];
      out_b[n] = kUnitCorners[i];
      ++n;
    }
    if (in_i != in_j) {
      const double t = (near_m - p[i].z()) / (p[j].z() - p[i].z());
      out_p[n] = p[i] + t * (p[j] - p[i]);
      const auto& bi = kUnitCorners[i];
      const auto& bj = kUnitCorners[j];
      const float tf = static_cast<float>(t);
      out_b[n] = {bi[0] + tf * (bj[0] - bi[0]), bi[1] + tf * (bj[1] - bi[1])};
      ++n;
    }
  }
  return n;
}

// Scans the rows [row_begin, row_end) of one setup triangle into the z-buffer.
void ScanTriangle(const Setup& s, int row_begin, int row_end, Image<float>& depth,
                  Image<std::int32_t>& triangle_id, Image<std::int16_t>& mesh_index,
                  Image<Eigen::Vector2f>& barycentric) {
  const int y0 = std::max(s.min_y, row_begin);
  const int y1 = std::min(s.max_y, row_end - 1);
  const std::int64_t scale = 1 << kSubpixelBits;
  std::array<std::int64_t, 3> step_x{};
  std::array<std::int64_t, 3> step_y{};
  std::array<std::int64_t, 3> row_start{};
  for (int i = 0; i < 3; ++i) {
    const int a = (i + 1) % 3;
    const int b = (i + 2) % 3;
    const std::int64_t dx = s.x[b] - s.x[a];
    const std::int64_t dy = s.y[b] - s.y[a];
    step_x[i] = -dy * scale;
    step_y[i] = dx * scale;
    row_start[i] = dx * (y0 * scale - s.y[a]) - dy * (s.min_x * scale - s.x[a]) + s.bias[i];
  }
  const auto& cb = s.corner_barycentric;
  for (int py = y0; py <= y1; ++py) {
    std::int64_t e0 = row_start[0];
    std::int64_t e1 = row_start[1];
    std::int64_t e2 = row_start[2];
    float* depth_row = depth.row(py);
    for (int px = s.min_x; px <= s.max_x; ++px) {
      if ((e0 | e1 | e2) >= 0) {
        // Perspective-correct interpolation: 1/Z and corner weight / Z are affine on screen.
        const double w0 = s.a[0] * px + s.b[0] * py + s.c[0];
        const double w1 = s.a[1] * px + s.b[1] * py + s.c[1];
        const double w2 = s.a[2] * px + s.b[2] * py + s.c[2];
        const double z = 1.0 / (w0 + w1 + w2);
        if (z < depth_row[px]) {
          depth_row[px] = static_cast<float>(z);
          triangle_id(px, py) = s.triangle;
          mesh_index(px, py) = static_cast<std::int16_t>(s.mesh);
          const double p0 = w0 * z;
          const double p1 = w1 * z;
          const double p2 = w2 * z;
          barycentric(px, py) = {static_cast<float>(p0 * cb[0][0] + p1 * cb[1][0] + p2 * cb[2][0]),
                                 static_cast<float>(p0 * cb[0][1] + p1 * cb[1][1] + p2 * cb[2][1])};
        }
      }
      e0 += step_x[0];
      e1 += step_x[1];
      e2 += step_x[2];
    }
    row_start[0] += step_y[0];
    row_start[1] += step_y[1];
    row_start[2] += step_y[2];
  }
}

template <typename T>
void EnsureSize(Image<T>& image, int width, int height, const T& fill) {
  if (image.width() != width || image.height() != height) image.Resize(width, height, fill);
}

}  // namespace

Rasterizer::Rasterizer(const RasterizerOptions& options) : options_(options) {
  BODIES_CHECK(options_.near_m > 0 && options_.band_rows > 0 && options_.ambient >= 0 &&
                   options_.ambient <= 1,
               "rasterizer options");
}

void Rasterizer::Render(const PinholeCamera& camera, const Eigen::Isometry3d& camera_from_world,
                        std::span<const MeshView> meshes, RenderBuffers& out) {
  const int width = camera.width;
  const int height = camera.height;
  BODIES_CHECK(width > 0 && height > 0, "camera size");
  BODIES_CHECK(meshes.size() <= static_cast<std::size_t>(std::numeric_limits<std::int16_t>::max()),
               "too many meshes");
  const bool parallel = static_cast<double>(width) * height >= options_.parallel_min_pixels;

  // 1. Vertices into the camera frame, projected.
  vertex_offset_.assign(meshes.size() + 1, 0);
  triangle_offset_.assign(meshes.size() + 1, 0);
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    BODIES_CHECK(meshes[m].vertices.size() % 3 == 0, "mesh vertices must be 3V doubles");
    BODIES_CHECK(meshes[m].texture == nullptr ||
                     meshes[m].corner_uvs.size() == 3 * meshes[m].triangles.size(),
                 "a textured mesh needs 3 UVs per triangle");
    vertex_offset_[m + 1] = vertex_offset_[m] + meshes[m].vertices.size() / 3;
    triangle_offset_[m + 1] = triangle_offset_[m] + meshes[m].triangles.size();
  }
  vertices_.resize(vertex_offset_.back());
  setups_.resize(triangle_offset_.back());
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const Eigen::Isometry3d camera_from_mesh = camera_from_world * meshes[m].world_from_mesh;
    const Eigen::Matrix3d rotation = camera_from_mesh.linear();
    const Eigen::Vector3d translation = camera_from_mesh.translation();
    const double* xyz = meshes[m].vertices.data();
    Vertex* dst = vertices_.data() + vertex_offset_[m];
    const double near_m = options_.near_m;
    ParallelFor(meshes[m].vertices.size() / 3, parallel ? kVertexGrain : SIZE_MAX,
                [&](std::size_t begin, std::size_t end) {
                  for (std::size_t i = begin; i < end; ++i) {
                    Vertex& v = dst[i];
                    v.in_camera =
                        rotation * Eigen::Vector3d(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]) +
                        translation;
                    const double z = v.in_camera.z();
                    if (z >= near_m) {
                      v.u = camera.fx * v.in_camera.x() / z + camera.cx;
                      v.v = camera.fy * v.in_camera.y() / z + camera.cy;
                    }
                  }
                });
  }

  // 2. Triangle setup (parallel); triangles crossing the near plane are marked for clipping.
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const MeshView& mesh = meshes[m];
    const Vertex* verts = vertices_.data() + vertex_offset_[m];
    const int num_vertices = static_cast<int>(mesh.vertices.size() / 3);
    Setup* dst = setups_.data() + triangle_offset_[m];
    const double near_m = options_.near_m;
    ParallelFor(mesh.triangles.size(), parallel ? kTriangleGrain : SIZE_MAX,
                [&](std::size_t begin, std::size_t end) {
                  for (std::size_t t = begin; t < end; ++t) {
                    const Eigen::Vector3i& tri = mesh.triangles[t];
                    Setup& s = dst[t];
                    s.state = Setup::State::kSkip;
                    s.triangle = static_cast<std::int32_t>(t);
                    s.mesh = static_cast<std::int32_t>(m);
                    BODIES_CHECK(tri.minCoeff() >= 0 && tri.maxCoeff() < num_vertices,
                                 "triangle index out of range");
                    int in_front = 0;
                    for (int k = 0; k < 3; ++k) in_front += verts[tri[k]].in_camera.z() >= near_m;
                    if (in_front == 0) continue;
                    if (in_front < 3) {
                      s.state = Setup::State::kClip;
                      continue;
                    }
                    std::array<Corner, 3> c;
                    for (int k = 0; k < 3; ++k) {
                      const Vertex& v = verts[tri[k]];
                      c[k] = {v.u, v.v, v.in_camera.z(), kUnitCorners[k]};
                    }
                    if (SetupTriangle(c, mesh.cull_back_faces, width, height, s)) {
                      s.state = Setup::State::kDraw;
                    }
                  }
                });
  }

  // 3. Clip (rare: only triangles crossing the near plane, such as a floor under the camera),
  //    then bin every drawable triangle into the bands its bounding box touches, in draw order.
  clipped_.clear();
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const MeshView& mesh = meshes[m];
    const Vertex* verts = vertices_.data() + vertex_offset_[m];
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      if (setups_[triangle_offset_[m] + t].state != Setup::State::kClip) continue;
      const Eigen::Vector3i& tri = mesh.triangles[t];
      std::array<Eigen::Vector3d, 3> p = {verts[tri[0]].in_camera, verts[tri[1]].in_camera,
                                          verts[tri[2]].in_camera};
      std::array<Eigen::Vector3d, 4> poly;
      std::array<std::array<float, 2>, 4> poly_b;
      const int n = ClipToNearPlane(p, options_.near_m, poly, poly_b);
      for (int k = 1; k + 1 < n; ++k) {
        std::array<Corner, 3> c;
        const std::array<int, 3> ids = {0, k, k + 1};
        for (int i = 0; i < 3; ++i) {
          const Eigen::Vector3d& q = poly[ids[i]];
          c[i] = {camera.fx * q.x() / q.z() + camera.cx, camera.fy * q.y() / q.z() + camera.cy,
                  q.z(), poly_b[ids[i]]};
        }
        Setup s;
        s.triangle = static_cast<std::int32_t>(t);
        s.mesh = static_cast<std::int32_t>(m);
        if (SetupTriangle(c, mesh.cull_back_faces, width, height, s)) {
          s.state = Setup::State::kDraw;
          clipped_.push_back(s);
        }
      }
    }
  }
  const int band_rows = options_.band_rows;
  const int num_bands = (height + band_rows - 1) / band_rows;
  if (static_cast<int>(bins_.size()) < num_bands) bins_.resize(num_bands);
  for (int b = 0; b < num_bands; ++b) bins_[b].clear();
  const auto bin = [&](const Setup& s, std::uint32_t index) {
    for (int b = s.min_y / band_rows; b <= s.max_y / band_rows; ++b) bins_[b].push_back(index);
  };
  for (std::size_t i = 0; i < setups_.size(); ++i) {
    if (setups_[i].state == Setup::State::kDraw) bin(setups_[i], static_cast<std::uint32_t>(i));
  }
  for (std::size_t i = 0; i < clipped_.size(); ++i) {
    bin(clipped_[i], static_cast<std::uint32_t>(setups_.size() + i));
  }

  // 4. Scan bands in parallel: each band owns its rows of every buffer, and draws its triangles
  //    in the same order whatever the thread count, so the result is deterministic.
  EnsureSize(out.depth_m, width, height, 0.f);
  EnsureSize(out.triangle_id, width, height, std::int32_t{-1});
  EnsureSize(out.object_id, width, height, std::int16_t{-1});
  EnsureSize(out.barycentric, width, height, Eigen::Vector2f(Eigen::Vector2f::Zero()));
  EnsureSize(mesh_index_, width, height, std::int16_t{-1});
  if (options_.render_normals)
    EnsureSize(out.normal, width, height, Eigen::Vector3f(Eigen::Vector3f::Zero()));
  if (options_.render_rgb) EnsureSize(out.rgb, width, height, Rgb8{0, 0, 0});
  out.depth_m.Fill(kFarDepth);
  ParallelFor(num_bands, parallel ? 1 : SIZE_MAX, [&](std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b) {
      const int row_begin = static_cast<int>(b) * band_rows;
      const int row_end = std::min(height, row_begin + band_rows);
      for (std::uint32_t index : bins_[b]) {
        const Setup& s = index < setups_.size() ? setups_[index] : clipped_[index - setups_.size()];
        ScanTriangle(s, row_begin, row_end, out.depth_m, out.triangle_id, mesh_index_,
                     out.barycentric);
      }
    }
  });

  // 5. Resolve: empty pixels, object ids, face normals and shading.
  ParallelFor(height, parallel ? static_cast<std::size_t>(band_rows) : SIZE_MAX,
              [&](std::size_t begin, std::size_t end) {
                for (int y = static_cast<int>(begin); y < static_cast<int>(end); ++y) {
                  ResolveRow(camera, meshes, y, out);
                }
              });
}

void Rasterizer::ResolveRow(const PinholeCamera& camera, std::span<const MeshView> meshes, int y,
                            RenderBuffers& out) const {
  for (int x = 0; x < camera.width; ++x) {
    float& depth = out.depth_m(x, y);
    if (depth == kFarDepth) {
      depth = 0.f;
      out.triangle_id(x, y) = -1;
      out.object_id(x, y) = -1;
      out.barycentric(x, y).setZero();
      if (options_.render_normals) out.normal(x, y).setZero();
      if (options_.render_rgb) out.rgb(x, y) = {0, 0, 0};
      continue;
    }
    const int m = mesh_index_(x, y);
    const MeshView& mesh = meshes[m];
    out.object_id(x, y) = mesh.object_id;
    if (!options_.render_normals && !options_.render_rgb) continue;
    const int t = out.triangle_id(x, y);
    const Eigen::Vector3i& tri = mesh.triangles[t];
    const Vertex* verts = vertices_.data() + vertex_offset_[m];
    const Eigen::Vector3d& a = verts[tri[0]].in_camera;
    Eigen::Vector3d n = (verts[tri[1]].in_camera - a).cross(verts[tri[2]].in_camera - a);
    n.normalize();
    if (n.dot(a) > 0) n = -n;  // face the camera (the ray from the camera to the point is +a)
    if (options_.render_normals) out.normal(x, y) = n.cast<float>();
    if (!options_.render_rgb) continue;
    const Eigen::Vector3d ray = camera.Unproject(x, y, depth).normalized();
    const double shade = options_.ambient + (1.0 - options_.ambient) * std::max(0.0, -n.dot(ray));
    Rgb8 albedo = mesh.colour;
    if (mesh.texture != nullptr && !mesh.texture->empty()) {
      const Eigen::Vector2f& b = out.barycentric(x, y);
      const Eigen::Vector2f uv = (1.f - b.x() - b.y()) * mesh.corner_uvs[3 * t] +
                                 b.x() * mesh.corner_uvs[3 * t + 1] +
                                 b.y() * mesh.corner_uvs[3 * t + 2];
      const Image<Rgb8>& tex = *mesh.texture;
      // Nearest texel; v is up in UV space and down in the image.
      const int tx =
          std::clamp(static_cast<int>(std::lround(uv.x() * (tex.width() - 1))), 0, tex.width() - 1);
      const int ty = std::clamp(static_cast<int>(std::lround((1.f - uv.y()) * (tex.height() - 1))),
                                0, tex.height() - 1);
      albedo = tex(tx, ty);
    }
    Rgb8& rgb = out.rgb(x, y);
    for (int c = 0; c < 3; ++c) {
      rgb[c] = static_cast<std::uint8_t>(std::lround(std::clamp(albedo[c] * shade, 0.0, 255.0)));
    }
  }
}

}  // namespace bodies
