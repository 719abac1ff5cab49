#pragma once

// Outward 2D normals of a region from the gradient of its Gaussian-blurred image (Eq. (3)),
// shared by the depth contour and the mesh silhouette.
//
// Eq. (3) blurs the thin contour image itself; but the gradient of a blurred line vanishes on
// the line and flips sign across it, so its direction at a contour pixel is noise and its sense
// (in or out) is lost. We blur a filled region image instead (positive inside, 0 outside): its
// gradient is largest on the boundary and points inwards, so -gradient is the outward normal.

#include <span>

#include <Eigen/Core>

#include "core/image.h"

namespace bodies {

class RegionGradient {
 public:
  // Blurs `region` (Gaussian, sigma in pixels) and takes Sobel derivatives, only inside the
  // bounding box of `pixels` grown by the kernel radius. Reuses its buffers.
  void Compute(const Image<float>& region, std::span<const Eigen::Vector2i> pixels,
               double sigma_px);

  // Unit outward normal (-gradient) at a pixel passed to Compute; zero where the gradient is
  // below min_magnitude (per pixel, in region units per pixel).
  Eigen::Vector2f OutwardNormal(const Eigen::Vector2i& pixel, float min_magnitude) const;

 private:
  int roi_x_ = 0;
  int roi_y_ = 0;
  Image<float> blurred_;
  Image<float> gradient_x_;
  Image<float> gradient_y_;
};

}  // namespace bodies
