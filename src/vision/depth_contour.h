#pragma once

// The depth-map contour of the person (paper §2.4) and its outward 2D normals (Eq. (3)).
//
// Boundary pixel: a person-mask pixel with fewer than 7 of its 8 neighbours within 3 cm in
// depth; neighbours without data or outside the image count as far. This is a depth rule, so it
// also finds occlusion boundaries inside the mask (an arm in front of the torso).
//
// Normals: -gradient of the Gaussian-blurred image I = mask / z (inverse depth on the person,
// 0 elsewhere). On the silhouette this is the blurred filled mask (see region_gradient.h for
// why not the thin contour line); inside the mask, inverse depth steps down from a nearer
// surface to a farther one, so the normal also points away from the occluding limb there,
// which a binary mask (flat inside) could not give. Where the person is cut by the image
// border the blurred image is flat across the border (replicated), so those boundary pixels get
// no normal and are dropped: they are not the person's silhouette.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/image.h"
#include "vision/region_gradient.h"

namespace bodies {

struct ContourOptions {
  float neighbour_depth_jump_m = 0.03f;  // §2.4: "small depth difference (3 cm)"
  int min_continuous_neighbours = 7;     // §2.4: boundary when fewer than 7 of 8
  double blur_sigma_px = 2.0;            // Gaussian G of Eq. (3)
  // Below this gradient of the blurred inverse depth (1/m per pixel) a pixel gets no normal and
  // is dropped: a 0.5 / m step blurred with sigma 2 px peaks near 0.1.
  float min_gradient = 1e-4f;

  void Check() const;  // throws InputError
};

struct ContourPixel {
  Eigen::Vector2i pixel;   // (u, v)
  Eigen::Vector2f normal;  // unit, image plane, pointing away from the person
};

// Whether pixel (x, y) lies on the outline of `mask` (non-zero = inside): a pixel of its
// 8-neighbourhood is off the mask or off the image.
inline bool OnMaskOutline(const Image<std::uint8_t>& mask, int x, int y) {
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (!mask.InBounds(x + dx, y + dy) || mask(x + dx, y + dy) == 0) return true;
  return false;
}

class DepthContourExtractor {
 public:
  explicit DepthContourExtractor(const ContourOptions& options = {});

  // depth_m: metres, 0 = no data; person_mask: non-zero = person (same size). Fills `contour`
  // (cleared first, capacity reused) in row-major order. Throws InputError on a size mismatch.
  void Extract(const Image<float>& depth_m, const Image<std::uint8_t>& person_mask,
               std::vector<ContourPixel>* contour);

 private:
  ContourOptions options_;
  std::vector<Eigen::Vector2i> boundary_;
  Image<float> inverse_depth_;
  RegionGradient gradient_;
};

}  // namespace bodies
