#pragma once

// Surface normals of an organized depth map (the n_i of Eq. (2), paper §2.3), for a list of
// pixels (the projected template vertices, a few thousand per outer iteration) or a whole frame.
//
// Estimator: a least-squares affine fit P(u, v) ~ P0 + du * T_u + dv * T_v over the
// (2r+1)^2 window around a pixel, using only neighbours with data whose depth is close to the
// centre's (so foreground and background are never mixed); the normal is
// T_v x T_u, oriented towards the camera. Unlike a centred difference it averages the disparity
// quantization of the sensor over the whole window, and unlike PCA it needs no eigen solve.
// Where a window is complete and depth-continuous the fit reduces to two separable filters
// (sum of du * P and dv * P), which the whole-frame path evaluates with OpenCV; every other
// pixel falls back to the per-pixel fit, so both paths give the same normals.

#include <span>
#include <vector>

#include <Eigen/Core>

#include "core/image.h"
#include "vision/organized_points.h"

namespace bodies {

struct NormalOptions {
  // Window radius r in pixels: 9x9, 3.2 cm at 2 m (a pixel spans 3.5 mm there). Wide enough to
  // average Kinect v1 noise (quantization steps of z^2 / 348 m, 11 mm at 2 m, plus axial
  // noise), narrow enough for a forearm (about 25 px wide at 2 m). Measured in
  // depth_normals_test under independent per-pixel noise, the mean angle error on a 45 degree
  // plane at 1.8 m is 11.4 / 5.8 / 3.5 / 2.4 degrees for r = 2 / 3 / 4 / 5.
  int window_radius_px = 4;
  // Neighbours farther in depth from the centre pixel than
  // max_depth_jump_m + max_depth_jump_per_m2 * z^2 are another surface. The z^2 term (three
  // Kinect v1 quantization steps, z^2 / 348 m each; the axial noise grows as z^2 too) keeps a
  // noisy wall or a floor seen at a grazing angle one surface, and on the fast path: with two
  // steps, 10 % of the pixels of a wall at 3.6 m took the per-pixel path. At 2 m: 6.4 cm.
  float max_depth_jump_m = 0.03f;
  float max_depth_jump_per_m2 = 3.0f / 348.0f;
  // Fewer usable neighbours than this fraction of the window: no normal (too close to a hole or
  // an edge for a reliable fit).
  float min_support_fraction = 0.4f;

  // Throws InputError when an option is out of range.
  void Check() const;
};

class NormalEstimator {
 public:
  explicit NormalEstimator(const NormalOptions& options = {});

  // Unit normal at pixel (x, y), facing the camera; zero when the pixel has no data or too
  // little support. Does not allocate.
  Eigen::Vector3f NormalAt(const OrganizedPoints& points, int x, int y) const;

  // normals[i] = NormalAt(pixels[i]) (zero for pixels outside the image). Resizes `normals`
  // to pixels.size(); no allocation when its capacity suffices.
  void ComputeAt(const OrganizedPoints& points, std::span<const Eigen::Vector2i> pixels,
                 std::vector<Eigen::Vector3f>* normals) const;

  // Normals of every pixel (zero where unknown). Reuses internal buffers and `normals`.
  void ComputeAll(const OrganizedPoints& points, Image<Eigen::Vector3f>* normals);

  const NormalOptions& options() const { return options_; }

 private:
  NormalOptions options_;
  int min_support_ = 0;
  std::vector<float> ramp_;  // -r..r: the du (or dv) weights of the separable sums
  std::vector<float> ones_;
  Image<Eigen::Vector3f> sum_du_point_;  // sum over the window of du * P
  Image<Eigen::Vector3f> sum_dv_point_;  // sum over the window of dv * P
  Image<float> window_min_z_;
  Image<float> window_max_z_;
};

// The depth difference beyond which a neighbour of a pixel at depth z is another surface.
inline float DepthJumpThreshold(const NormalOptions& options, float z) {
  return options.max_depth_jump_m + options.max_depth_jump_per_m2 * z * z;
}

}  // namespace bodies
