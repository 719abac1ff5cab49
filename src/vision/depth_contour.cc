#include "vision/depth_contour.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace bodies {

void ContourOptions::Check() const {
  if (!(neighbour_depth_jump_m > 0.0f))
    ThrowInputError("contour options", "neighbour_depth_jump_m must be > 0");
  if (min_continuous_neighbours < 1 || min_continuous_neighbours > 8) {
    ThrowInputError("contour options", "min_continuous_neighbours must be in [1, 8]");
  }
  if (!(blur_sigma_px > 0.0 && blur_sigma_px < 20.0))
    ThrowInputError("contour options", "blur_sigma_px must be in (0, 20)");
  if (!(min_gradient > 0.0f)) ThrowInputError("contour options", "min_gradient must be > 0");
}

DepthContourExtractor::DepthContourExtractor(const ContourOptions& options) : options_(options) {
  options_.Check();
}

void DepthContourExtractor::Extract(const Image<float>& depth_m,
                                    const Image<std::uint8_t>& person_mask,
                                    std::vector<ContourPixel>* contour) {
  BODIES_CHECK(contour != nullptr, "null output");
  if (depth_m.width() != person_mask.width() || depth_m.height() != person_mask.height()) {
    ThrowInputError("person mask",
                    "mask is " + std::to_string(person_mask.width()) + "x" +
                        std::to_string(person_mask.height()) + " but the depth image is " +
                        std::to_string(depth_m.width()) + "x" + std::to_string(depth_m.height()));
  }
  contour->clear();
  boundary_.clear();
  const int width = depth_m.width();
  const int height = depth_m.height();
  if (inverse_depth_.width() != width || inverse_depth_.height() != height) {
    inverse_depth_.Resize(width, height);
  }
  const float jump = options_.neighbour_depth_jump_m;
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* m_row = person_mask.row(y);
    const float* z_row = depth_m.row(y);
    float* i_row = inverse_depth_.row(y);
    for (int x = 0; x < width; ++x) {
      const float z = z_row[x];
      const bool person = m_row[x] != 0 && z > 0.0f;
      i_row[x] = person ? 1.0f / z : 0.0f;
      if (!person) continue;
      int continuous = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= height) continue;
        const float* n_row = depth_m.row(yy);
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx;
          if ((dx == 0 && dy == 0) || xx < 0 || xx >= width) continue;
          const float zn = n_row[xx];
          continuous += zn > 0.0f && std::abs(zn - z) <= jump ? 1 : 0;
        }
      }
      if (continuous < options_.min_continuous_neighbours) boundary_.emplace_back(x, y);
    }
  }
  if (boundary_.empty()) return;
  gradient_.Compute(inverse_depth_, boundary_, options_.blur_sigma_px);
  for (const Eigen::Vector2i& pixel : boundary_) {
    const Eigen::Vector2f normal = gradient_.OutwardNormal(pixel, options_.min_gradient);
    if (normal.isZero()) continue;
    contour->push_back({pixel, normal});
  }
}

}  // namespace bodies
