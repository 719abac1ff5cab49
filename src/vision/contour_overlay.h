#pragma once

// Contour overlays like the paper's Fig. 10: the depth map as a grey image with the depth contour
// (§2.4, Eq. 3) and the projected silhouette of the fitted mesh drawn over it, optionally with the
// contour correspondences as segments, so that a person can see where the contour term pulls.
//
// Grey: near bright, far dark, linear in depth between robust percentiles of the valid depths
// (so that one far wall pixel or a flying pixel does not wash out the person); pixels without a
// measurement (0, negative or not finite) are black and stay distinct from the farthest valid
// depth, which is drawn at far_grey > 0.

#include <cstdint>
#include <span>
#include <string>

#include <Eigen/Core>

#include "core/image.h"
#include "vision/depth_contour.h"
#include "vision/mesh_silhouette.h"

namespace bodies {

struct OverlayOptions {
  // Depths mapped to near_grey and far_grey: these percentiles of the valid depths.
  double near_percentile = 0.02;
  double far_percentile = 0.98;
  std::uint8_t near_grey = 255;
  std::uint8_t far_grey = 48;           // dark, but not the black of "no measurement"
  Rgb8 contour_rgb = {0, 230, 0};       // depth contour pixels: green
  Rgb8 silhouette_rgb = {255, 40, 40};  // mesh silhouette points: red
  Rgb8 segment_rgb = {255, 210, 0};     // correspondence segments: yellow
  double silhouette_radius_px = 1.5;    // discs, so the points read at 640 x 480
  int segment_thickness_px = 1;

  void Check() const;  // InputError for percentiles outside [0, 1] or not increasing, radius < 0
};

// A correspondence drawn as a segment: from a silhouette point to its depth-contour pixel.
struct OverlaySegment {
  Eigen::Vector2f from;  // (u, v) pixels
  Eigen::Vector2f to;
};

// The overlay, same size as depth_m (metres, 0 = no data). Drawn in this order, later on top:
// grey depth, segments, contour pixels, silhouette discs. Points outside the image are clipped.
Image<Rgb8> RenderContourOverlay(const Image<float>& depth_m,
                                 std::span<const ContourPixel> depth_contour,
                                 std::span<const SilhouetteVertex> silhouette,
                                 const OverlayOptions& options = {},
                                 std::span<const OverlaySegment> correspondences = {});

// 8-bit RGB PNG, written atomically. InputError naming `path` for an empty image, an encoding
// failure or an unwritable folder.
void WriteOverlayPng(const std::string& path, const Image<Rgb8>& image);

}  // namespace bodies
