#include "vision/mesh_silhouette.h"

#include <string>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace bodies {
namespace {

constexpr std::uint8_t kMaskOn = 255;

}  // namespace

void SilhouetteOptions::Check() const {
  if (!(blur_sigma_px > 0.0 && blur_sigma_px < 20.0)) {
    ThrowInputError("silhouette options", "blur_sigma_px must be in (0, 20)");
  }
  if (!(min_gradient > 0.0f)) ThrowInputError("silhouette options", "min_gradient must be > 0");
}

MeshSilhouetteExtractor::MeshSilhouetteExtractor(const SilhouetteOptions& options)
    : options_(options) {
  options_.Check();
}

void MeshSilhouetteExtractor::Extract(const Image<std::int32_t>& triangle_ids,
                                      const Image<Eigen::Vector2f>& barycentrics,
                                      std::span<const Eigen::Vector3i> triangles,
                                      std::vector<SilhouetteVertex>* silhouette) {
  BODIES_CHECK(silhouette != nullptr, "null output");
  const int width = triangle_ids.width();
  const int height = triangle_ids.height();
  if (barycentrics.width() != width || barycentrics.height() != height) {
    ThrowInputError("barycentric image", "size differs from the triangle id image's " +
                                             std::to_string(width) + "x" + std::to_string(height));
  }
  silhouette->clear();
  boundary_.clear();
  if (mask_.width() != width || mask_.height() != height) {
    mask_.Resize(width, height);
    eroded_.Resize(width, height);
    region_.Resize(width, height);
  }
  const auto num_triangles = static_cast<std::int32_t>(triangles.size());
  for (std::size_t i = 0; i < mask_.size(); ++i) {
    const std::int32_t id = triangle_ids.data()[i];
    if (id >= num_triangles || id < -1) {
      ThrowInputError("triangle id image",
                      "triangle id " + std::to_string(id) + " at pixel " +
                          std::to_string(i % static_cast<std::size_t>(width)) + "," +
                          std::to_string(i / static_cast<std::size_t>(width)) + " is not in [-1, " +
                          std::to_string(num_triangles) + ")");
    }
    mask_.data()[i] = id >= 0 ? kMaskOn : 0;
    region_.data()[i] = id >= 0 ? 1.0f : 0.0f;
  }
  // Boundary = mask minus its 3x3 erosion: the 8-connected inner ring. Outside the image is
  // background, so a body cut by the border has boundary pixels there (as the depth rule does).
  const cv::Mat mask(height, width, CV_8U, mask_.data());
  cv::Mat eroded(height, width, CV_8U, eroded_.data());
  cv::erode(mask, eroded, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* m_row = mask_.row(y);
    const std::uint8_t* e_row = eroded_.row(y);
    for (int x = 0; x < width; ++x) {
      if (m_row[x] != 0 && e_row[x] == 0) boundary_.emplace_back(x, y);
    }
  }
  if (boundary_.empty()) return;
  gradient_.Compute(region_, boundary_, options_.blur_sigma_px);

  pixels_of_slot_.clear();
  for (const Eigen::Vector2i& pixel : boundary_) {
    const Eigen::Vector3i& corners =
        triangles[static_cast<std::size_t>(triangle_ids(pixel.x(), pixel.y()))];
    const Eigen::Vector2f& b = barycentrics(pixel.x(), pixel.y());
    const float weights[3] = {b.x(), b.y(), 1.0f - b.x() - b.y()};
    int corner = 0;
    for (int c = 1; c < 3; ++c) corner = weights[c] > weights[corner] ? c : corner;
    const int vertex = corners[corner];
    if (vertex < 0)
      ThrowInputError("triangle list", "negative vertex index " + std::to_string(vertex));
    if (static_cast<std::size_t>(vertex) >= slot_of_vertex_.size()) {
      slot_of_vertex_.resize(static_cast<std::size_t>(vertex) + 1, -1);
    }
    int& slot = slot_of_vertex_[static_cast<std::size_t>(vertex)];
    if (slot < 0) {
      slot = static_cast<int>(silhouette->size());
      silhouette->push_back({vertex, Eigen::Vector2f::Zero(), Eigen::Vector2f::Zero()});
      pixels_of_slot_.push_back(0);
    }
    SilhouetteVertex& entry = (*silhouette)[static_cast<std::size_t>(slot)];
    entry.pixel += pixel.cast<float>();
    entry.normal += gradient_.OutwardNormal(pixel, options_.min_gradient);
    ++pixels_of_slot_[static_cast<std::size_t>(slot)];
  }
  // Average, normalize, and reset only the touched slots (no full clear per frame).
  std::size_t kept = 0;
  for (std::size_t i = 0; i < silhouette->size(); ++i) {
    SilhouetteVertex entry = (*silhouette)[i];
    slot_of_vertex_[static_cast<std::size_t>(entry.vertex)] = -1;
    entry.pixel /= static_cast<float>(pixels_of_slot_[i]);
    const float norm = entry.normal.norm();
    if (!(norm > 0.0f)) continue;  // normals cancelled: no usable direction
    entry.normal /= norm;
    (*silhouette)[kept++] = entry;
  }
  silhouette->resize(kept);
}

}  // namespace bodies
