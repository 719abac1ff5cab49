#include "vision/organized_points.h"

#include <cmath>

#include "core/error.h"

namespace bodies {

void OrganizedPoints::Compute(const Image<std::uint16_t>& depth, double depth_scale,
                              const PinholeCamera& camera, const std::string& source) {
  camera.Check(source.c_str());
  if (depth.width() != camera.width || depth.height() != camera.height) {
    ThrowInputError(source, "depth image is " + std::to_string(depth.width()) + "x" +
                                std::to_string(depth.height()) + " but the camera is " +
                                std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
  if (!(std::isfinite(depth_scale) && depth_scale > 0.0)) {
    ThrowInputError(source, "depth_scale must be finite and > 0");
  }
  const int width = camera.width;
  const int height = camera.height;
  if (points_.width() != width || points_.height() != height) {
    points_.Resize(width, height);
    depth_m_.Resize(width, height);
  }
  camera_ = camera;
  x_per_z_.resize(static_cast<std::size_t>(width));
  y_per_z_.resize(static_cast<std::size_t>(height));
  for (int u = 0; u < width; ++u) x_per_z_[u] = static_cast<float>((u - camera.cx) / camera.fx);
  for (int v = 0; v < height; ++v) y_per_z_[v] = static_cast<float>((v - camera.cy) / camera.fy);

  const auto scale = static_cast<float>(depth_scale);
  for (int v = 0; v < height; ++v) {
    const std::uint16_t* depth_row = depth.row(v);
    Eigen::Vector3f* point_row = points_.row(v);
    float* z_row = depth_m_.row(v);
    const float y_per_z = y_per_z_[v];
    for (int u = 0; u < width; ++u) {
      const float z = scale * static_cast<float>(depth_row[u]);
      z_row[u] = z;
      point_row[u] = Eigen::Vector3f(x_per_z_[u] * z, y_per_z * z, z);
    }
  }
}

}  // namespace bodies
