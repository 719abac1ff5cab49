#pragma once

// Depth image -> camera-frame points (paper §2.3: the depth map as an organized grid of points).
//
// Two images, each laid out for the loops that read it:
//  - points(): x, y, z together (Image<Eigen::Vector3f>, 12 bytes a pixel), because normal
//    estimation reads all three coordinates of every neighbour;
//  - depth_m(): z alone (Image<float>), because the depth-continuity tests of segmentation,
//    contours and the normals' fast path read only z: a third of the memory traffic.
// Missing data (depth 0) is z = 0 and the point (0, 0, 0).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/image.h"

namespace bodies {

class OrganizedPoints {
 public:
  // Fills the buffers from a depth image (0 = no measurement; z = value * depth_scale metres).
  // Reuses its buffers: no allocation once sized for a camera. Throws InputError, naming
  // `source`, when the image size differs from the camera's or depth_scale is not > 0.
  void Compute(const Image<std::uint16_t>& depth, double depth_scale, const PinholeCamera& camera,
               const std::string& source = "depth image");

  const Image<Eigen::Vector3f>& points() const { return points_; }
  const Image<float>& depth_m() const { return depth_m_; }
  const PinholeCamera& camera() const { return camera_; }
  int width() const { return depth_m_.width(); }
  int height() const { return depth_m_.height(); }
  bool IsValid(int x, int y) const { return depth_m_(x, y) > 0.0f; }

 private:
  PinholeCamera camera_;
  // (u - cx) / fx per column and (v - cy) / fy per row: the unprojection without a division.
  std::vector<float> x_per_z_;
  std::vector<float> y_per_z_;
  Image<Eigen::Vector3f> points_;
  Image<float> depth_m_;
};

}  // namespace bodies
