#include "pipeline/texture_baker.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/parallel.h"
#include "model/mesh_export.h"

namespace bodies {
namespace {

constexpr int kMinTextureSize = 8;
constexpr int kMaxTextureSize = 8192;
// Triangles per parallel task in AddFrame: a MakeHuman triangle holds ~20 texels at 1024^2, so a
// task is a few thousand texel gathers, far above the task overhead.
constexpr std::size_t kTrianglesPerTask = 256;
// The UV layout is drawn as a flat mesh at this depth in front of a unit-focal camera, so that the
// perspective projection is the identity on (x, y) and the barycentrics are exactly affine.
constexpr double kLayoutDepth = 1.0;
// Colour of a texture in which no texel was ever observed.
constexpr float kNothingSeenGrey = 128.f;

// Union-find over triangles, for the UV charts.
int FindRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

// Breadth-first fill of the texels whose distance is -1 and for which `may_enter(from, to)` holds,
// starting from every texel with distance 0. Each filled texel gets the mean colour of its
// 8-neighbours one layer closer to the sources, so colours spread from the nearest sources.
template <typename MayEnter>
void FillByDilation(int size, std::vector<int>& distance, std::vector<Eigen::Vector3f>& colour,
                    MayEnter may_enter) {
  std::vector<int> queue;
  queue.reserve(distance.size());
  for (int i = 0; i < static_cast<int>(distance.size()); ++i) {
    if (distance[i] == 0) queue.push_back(i);
  }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const int i = queue[head];
    const int x = i % size;
    const int y = i / size;
    const int d = distance[i];
    if (d > 0) {
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      int count = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx;
          const int ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= size || ny >= size) continue;
          const int n = ny * size + nx;
          if (distance[n] == d - 1 && may_enter(n, i)) {
            sum += colour[n];
            ++count;
          }
        }
      }
      colour[i] = sum / static_cast<float>(count);  // count >= 1: whoever queued i is such
    }
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx;
        const int ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= size || ny >= size) continue;
        const int n = ny * size + nx;
        if (distance[n] == -1 && may_enter(i, n)) {
          distance[n] = d + 1;
          queue.push_back(n);
        }
      }
    }
  }
}

}  // namespace

void TextureBakerOptions::Check() const {
  const char* source = "texture baker options";
  if (texture_size < kMinTextureSize || texture_size > kMaxTextureSize) {
    ThrowInputError(source, "texture_size " + std::to_string(texture_size) + " is outside [" +
                                std::to_string(kMinTextureSize) + ", " +
                                std::to_string(kMaxTextureSize) + "]");
  }
  if (frame_stride < 1) {
    ThrowInputError(source, "frame_stride " + std::to_string(frame_stride) + " is below 1");
  }
  if (!(min_cosine >= 0 && min_cosine < 1)) {
    ThrowInputError(source, "min_cosine " + std::to_string(min_cosine) + " is outside [0, 1)");
  }
  if (!(depth_tolerance_m >= 0)) {
    ThrowInputError(source,
                    "depth_tolerance_m " + std::to_string(depth_tolerance_m) + " is negative");
  }
}

TextureBaker::TextureBaker(const BodyModel& model, const TextureBakerOptions& options)
    : model_(model), options_(options) {
  options_.Check();
  const int num_triangles = model.num_triangles();
  if (model.corner_uvs.size() != 3 * model.triangles.size() || num_triangles == 0) {
    ThrowInputError(model.name, "the model has no per-corner texture coordinates to bake into");
  }
  for (const Eigen::Vector2f& uv : model.corner_uvs) {
    if (!uv.allFinite()) ThrowInputError(model.name, "a texture coordinate is not finite");
  }

  // Rasterise the UV layout: one corner per vertex, so triangle ids are model triangles and the
  // barycentrics are in the model's corner order. Texel centre (x + 0.5, y + 0.5) / size in
  // (u, 1 - v) lands on the rasteriser's integer pixel centre (x, y).
  const int size = options_.texture_size;
  std::vector<double> layout(9 * static_cast<std::size_t>(num_triangles));
  std::vector<Eigen::Vector3i> corners(num_triangles);
  for (int c = 0; c < 3 * num_triangles; ++c) {
    const Eigen::Vector2f& uv = model.corner_uvs[c];
    layout[3 * c] = uv.x() * size - 0.5;
    layout[3 * c + 1] = (1.0 - uv.y()) * size - 0.5;
    layout[3 * c + 2] = kLayoutDepth;
  }
  for (int t = 0; t < num_triangles; ++t) corners[t] = Eigen::Vector3i(3 * t, 3 * t + 1, 3 * t + 2);
  PinholeCamera layout_camera;
  layout_camera.width = size;
  layout_camera.height = size;
  layout_camera.fx = layout_camera.fy = kLayoutDepth;
  layout_camera.cx = layout_camera.cy = 0;
  MeshView layout_view;
  layout_view.vertices = layout;
  layout_view.triangles = corners;
  RenderBuffers layout_render;
  Rasterizer layout_rasterizer;
  layout_rasterizer.Render(layout_camera, Eigen::Isometry3d::Identity(), {&layout_view, 1},
                           layout_render);

  // Group the covered texels by triangle (counting sort), so that a frame poses each triangle's
  // corners once and then walks its texels.
  triangle_first_.assign(num_triangles + 1, 0);
  const std::int32_t* ids = layout_render.triangle_id.data();
  const std::size_t num_texels = layout_render.triangle_id.size();
  for (std::size_t i = 0; i < num_texels; ++i) {
    if (ids[i] >= 0) ++triangle_first_[ids[i] + 1];
  }
  std::partial_sum(triangle_first_.begin(), triangle_first_.end(), triangle_first_.begin());
  const int covered = triangle_first_.back();
  texel_index_.resize(covered);
  texel_barycentric_.resize(covered);
  std::vector<std::int32_t> next(triangle_first_.begin(), triangle_first_.end() - 1);
  for (std::size_t i = 0; i < num_texels; ++i) {
    if (ids[i] < 0) continue;
    const int slot = next[ids[i]]++;
    texel_index_[slot] = static_cast<std::int32_t>(i);
    texel_barycentric_[slot] = layout_render.barycentric.data()[i];
  }
  accumulated_.assign(covered, Eigen::Vector4f::Zero());

  // Winding: the signed volume of the rest mesh is positive when triangles wind counter-clockwise
  // seen from outside, so that the cross product points out of the body.
  double volume = 0;
  for (const Eigen::Vector3i& tri : model.triangles) {
    const Eigen::Vector3d a = model.vertex_mean.segment<3>(3 * tri[0]);
    const Eigen::Vector3d b = model.vertex_mean.segment<3>(3 * tri[1]);
    const Eigen::Vector3d c = model.vertex_mean.segment<3>(3 * tri[2]);
    volume += a.dot(b.cross(c));
  }
  orientation_sign_ = volume < 0 ? -1.0 : 1.0;
  ComputeCharts();
}

void TextureBaker::ComputeCharts() {
  // Two triangles are in the same UV chart when they share a mesh edge with the same UVs at both
  // ends (a seam splits the UVs). Edges are sorted by their vertex pair to find the sharing ones.
  struct Edge {
    std::uint64_t key;
    int triangle;
    Eigen::Vector2f uv_low, uv_high;  // UVs at the lower and the higher vertex index
  };
  const int num_triangles = model_.num_triangles();
  std::vector<Edge> edges;
  edges.reserve(3 * static_cast<std::size_t>(num_triangles));
  for (int t = 0; t < num_triangles; ++t) {
    for (int k = 0; k < 3; ++k) {
      int i = k;
      int j = (k + 1) % 3;
      if (model_.triangles[t][i] > model_.triangles[t][j]) std::swap(i, j);
      const auto low = static_cast<std::uint64_t>(model_.triangles[t][i]);
      const auto high = static_cast<std::uint64_t>(model_.triangles[t][j]);
      edges.push_back(
          {(low << 32) | high, t, model_.corner_uvs[3 * t + i], model_.corner_uvs[3 * t + j]});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const Edge& a, const Edge& b) {
    return a.key != b.key ? a.key < b.key : a.triangle < b.triangle;
  });
  std::vector<int> parent(num_triangles);
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t e = 0; e + 1 < edges.size(); ++e) {
    for (std::size_t f = e + 1; f < edges.size() && edges[f].key == edges[e].key; ++f) {
      if (edges[f].uv_low == edges[e].uv_low && edges[f].uv_high == edges[e].uv_high) {
        parent[FindRoot(parent, edges[f].triangle)] = FindRoot(parent, edges[e].triangle);
      }
    }
  }
  texel_chart_.resize(texel_index_.size());
  for (int t = 0; t < num_triangles; ++t) {
    const int chart = FindRoot(parent, t);
    for (int k = triangle_first_[t]; k < triangle_first_[t + 1]; ++k) texel_chart_[k] = chart;
  }
}

bool TextureBaker::AddFrame(const Skinner& posed_skinner, const Image<Rgb8>& rgb,
                            const PinholeCamera& camera) {
  BODIES_CHECK(&posed_skinner.model() == &model_, "the skinner poses another model");
  camera.Check("texture baker camera");
  if (rgb.width() != camera.width || rgb.height() != camera.height) {
    ThrowInputError("rgb frame", "is " + std::to_string(rgb.width()) + "x" +
                                     std::to_string(rgb.height()) + ", the camera is " +
                                     std::to_string(camera.width) + "x" +
                                     std::to_string(camera.height));
  }
  const bool use = calls_ % options_.frame_stride == 0;
  ++calls_;
  if (!use) return false;
  ++frames_used_;

  // Posed vertices (camera frame) and their area-weighted normals, pointing out of the body.
  posed_skinner.PoseVertices(posed_vertices_);
  const int num_vertices = model_.num_vertices();
  vertex_normals_.setZero(3 * num_vertices);
  for (const Eigen::Vector3i& tri : model_.triangles) {
    const Eigen::Vector3d a = posed_vertices_.segment<3>(3 * tri[0]);
    const Eigen::Vector3d n =
        orientation_sign_ * (posed_vertices_.segment<3>(3 * tri[1]) - a)
                                .cross(posed_vertices_.segment<3>(3 * tri[2]) - a);
    for (int k = 0; k < 3; ++k) vertex_normals_.segment<3>(3 * tri[k]) += n;
  }

  // The z-buffer of the posed body in this camera: which surface each pixel sees.
  MeshView view;
  view.vertices = {posed_vertices_.data(), static_cast<std::size_t>(posed_vertices_.size())};
  view.triangles = model_.triangles;
  rasterizer_.Render(camera, Eigen::Isometry3d::Identity(), {&view, 1}, render_);

  const double near_m = rasterizer_.options().near_m;
  const double min_cosine = options_.min_cosine;
  const double depth_tolerance_m = options_.depth_tolerance_m;
  ParallelFor(model_.triangles.size(), kTrianglesPerTask, [&](std::size_t begin, std::size_t end) {
    for (std::size_t t = begin; t < end; ++t) {
      const int first = triangle_first_[t];
      const int last = triangle_first_[t + 1];
      if (first == last) continue;
      const Eigen::Vector3i& tri = model_.triangles[t];
      const Eigen::Vector3d a = posed_vertices_.segment<3>(3 * tri[0]);
      const Eigen::Vector3d b = posed_vertices_.segment<3>(3 * tri[1]);
      const Eigen::Vector3d c = posed_vertices_.segment<3>(3 * tri[2]);
      if (a.z() < near_m || b.z() < near_m || c.z() < near_m) continue;
      // A triangle facing away has no texel the camera sees (the ray to the camera is -a).
      if (orientation_sign_ * (b - a).cross(c - a).dot(a) >= 0) continue;
      const Eigen::Vector3d na = vertex_normals_.segment<3>(3 * tri[0]);
      const Eigen::Vector3d nb = vertex_normals_.segment<3>(3 * tri[1]);
      const Eigen::Vector3d nc = vertex_normals_.segment<3>(3 * tri[2]);
      for (int k = first; k < last; ++k) {
        const double b1 = texel_barycentric_[k].x();
        const double b2 = texel_barycentric_[k].y();
        const double b0 = 1.0 - b1 - b2;
        const Eigen::Vector3d point = b0 * a + b1 * b + b2 * c;
        const Eigen::Vector3d normal = (b0 * na + b1 * nb + b2 * nc).normalized();
        // Foreshortening: cosine between the outward normal and the direction to the camera.
        const double cosine = -normal.dot(point) / point.norm();
        if (!(cosine >= min_cosine)) continue;
        const double u = camera.fx * point.x() / point.z() + camera.cx;
        const double v = camera.fy * point.y() / point.z() + camera.cy;
        const long px = std::lround(u);
        const long py = std::lround(v);
        if (px < 0 || py < 0 || px >= camera.width || py >= camera.height) continue;
        const float seen_depth = render_.depth_m(static_cast<int>(px), static_cast<int>(py));
        // max(): rounding can put a head-on cosine a hair above 1.
        const double slope = std::sqrt(std::max(0.0, 1.0 - cosine * cosine)) / cosine;
        const double tolerance = depth_tolerance_m + point.z() / camera.fx * slope;
        // Visible: the z-buffer at its pixel holds this surface, not a nearer one (or nothing).
        if (!(seen_depth > 0 && std::abs(point.z() - seen_depth) <= tolerance)) continue;
        // Bilinear RGB at the projection (pixel centres on integers) over the neighbours that
        // see the same surface, so that colours across an occluding edge or the silhouette do
        // not bleed in. The nearest pixel is one of them, so the weights never sum to zero.
        const int x0 =
            std::clamp(static_cast<int>(std::floor(u)), 0, std::max(camera.width - 2, 0));
        const int y0 =
            std::clamp(static_cast<int>(std::floor(v)), 0, std::max(camera.height - 2, 0));
        const double fu = std::clamp(u - x0, 0.0, 1.0);
        const double fv = std::clamp(v - y0, 0.0, 1.0);
        Eigen::Vector3f colour = Eigen::Vector3f::Zero();
        float colour_weight = 0;
        for (int dy = 0; dy <= 1; ++dy) {
          for (int dx = 0; dx <= 1; ++dx) {
            const int x = std::min(x0 + dx, camera.width - 1);
            const int y = std::min(y0 + dy, camera.height - 1);
            const float depth = render_.depth_m(x, y);
            if (!(depth > 0 && std::abs(point.z() - depth) <= tolerance)) continue;
            const auto w = static_cast<float>((dx == 1 ? fu : 1 - fu) * (dy == 1 ? fv : 1 - fv));
            const Rgb8& pixel = rgb(x, y);
            colour += w * Eigen::Vector3f(pixel[0], pixel[1], pixel[2]);
            colour_weight += w;
          }
        }
        if (!(colour_weight > 0)) continue;
        const auto weight = static_cast<float>(cosine);
        Eigen::Vector4f& sum = accumulated_[k];
        sum.head<3>() += (weight / colour_weight) * colour;
        sum[3] += weight;
      }
    }
  });
  return true;
}

Image<Rgb8> TextureBaker::Finish() const {
  const int size = options_.texture_size;
  const std::size_t num_texels = static_cast<std::size_t>(size) * size;
  std::vector<Eigen::Vector3f> colour(num_texels, Eigen::Vector3f::Zero());
  std::vector<int> chart(num_texels, -1);
  std::vector<int> distance(num_texels, -1);
  Eigen::Vector3d observed_sum = Eigen::Vector3d::Zero();
  int observed = 0;
  for (std::size_t k = 0; k < texel_index_.size(); ++k) {
    const int i = texel_index_[k];
    chart[i] = texel_chart_[k];
    const Eigen::Vector4f& sum = accumulated_[k];
    if (sum[3] > 0) {
      colour[i] = sum.head<3>() / sum[3];
      distance[i] = 0;
      observed_sum += colour[i].cast<double>();
      ++observed;
    }
  }
  // Unseen chart texels: from the nearest observed texels of the same chart.
  FillByDilation(size, distance, colour,
                 [&](int from, int to) { return chart[to] >= 0 && chart[to] == chart[from]; });
  // Charts never observed at all: the mean observed colour. Then every chart texel is a source
  // for the gutter and the space between charts.
  const Eigen::Vector3f mean = observed > 0
                                   ? Eigen::Vector3f((observed_sum / observed).cast<float>())
                                   : Eigen::Vector3f::Constant(kNothingSeenGrey);
  const bool any_chart = !texel_index_.empty();
  for (std::size_t i = 0; i < num_texels; ++i) {
    if (chart[i] >= 0) {
      if (distance[i] < 0) colour[i] = mean;
      distance[i] = 0;
    } else {
      distance[i] = -1;
      if (!any_chart) colour[i] = mean;
    }
  }
  FillByDilation(size, distance, colour, [&](int, int to) { return chart[to] < 0; });

  Image<Rgb8> texture(size, size);
  for (std::size_t i = 0; i < num_texels; ++i) {
    Rgb8& out = texture.data()[i];
    for (int ch = 0; ch < 3; ++ch) {
      out[ch] = static_cast<std::uint8_t>(std::lround(std::clamp(colour[i][ch], 0.f, 255.f)));
    }
  }
  return texture;
}

Image<std::uint8_t> TextureBaker::ObservedMask() const {
  constexpr std::uint8_t kObserved = 255;
  Image<std::uint8_t> mask(options_.texture_size, options_.texture_size, 0);
  for (std::size_t k = 0; k < texel_index_.size(); ++k) {
    if (accumulated_[k][3] > 0) mask.data()[texel_index_[k]] = kObserved;
  }
  return mask;
}

double TextureBaker::ObservedFraction() const {
  if (texel_index_.empty()) return 0;
  const auto observed = std::count_if(accumulated_.begin(), accumulated_.end(),
                                      [](const Eigen::Vector4f& sum) { return sum[3] > 0; });
  return static_cast<double>(observed) / static_cast<double>(texel_index_.size());
}

std::vector<unsigned char> EncodeTexturePng(const Image<Rgb8>& texture) {
  if (texture.empty()) ThrowInputError("texture", "the texture image is empty");
  cv::Mat bgr(texture.height(), texture.width(), CV_8UC3);
  for (int y = 0; y < texture.height(); ++y) {
    const Rgb8* in = texture.row(y);
    auto* out = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < texture.width(); ++x) out[x] = cv::Vec3b(in[x][2], in[x][1], in[x][0]);
  }
  std::vector<unsigned char> encoded;
  if (!cv::imencode(".png", bgr, encoded)) ThrowInputError("texture", "PNG encoding failed");
  return encoded;
}

void WriteTexturePng(const std::string& path, const Image<Rgb8>& texture) {
  if (texture.empty()) ThrowInputError(path, "the texture image is empty");
  const std::vector<unsigned char> encoded = EncodeTexturePng(texture);
  WriteFileAtomically(path, std::string(encoded.begin(), encoded.end()));
}

void WriteTexturedObj(const std::string& obj_path, const BodyModel& model,
                      const Eigen::VectorXd& vertices, const Image<Rgb8>& texture,
                      const std::string& texture_file_name) {
  if (texture_file_name.empty()) ThrowInputError(obj_path, "the texture file name is empty");
  if (model.corner_uvs.empty()) {
    ThrowInputError(obj_path, "the model has no texture coordinates for a textured OBJ");
  }
  const std::filesystem::path folder = std::filesystem::path(obj_path).parent_path();
  WriteTexturePng((folder / texture_file_name).string(), texture);
  ObjOptions options;
  options.texture_image = texture_file_name;
  WriteObj(obj_path, model, vertices, options);
}

}  // namespace bodies
