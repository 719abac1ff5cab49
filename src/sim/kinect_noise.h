#pragma once

// Kinect v1 (structured light) depth sensor model, applied to an ideal rendered depth map
// (DESIGN.md "Synthetic sequences and the sensor model"). Effects, each switchable:
//  - edge bleeding: foreground depth spreads 1-2 px into farther surfaces and empty background
//    (the correlation window straddles the discontinuity);
//  - lateral noise (Nguyen, Izadi, Lovell 2012): each pixel reads the ideal depth at a position
//    jittered by sigma_L = 0.8 + 0.035 theta / (pi/2 - theta) px (spatially correlated);
//  - axial noise (same source): sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 m, plus
//    0.0001 / sqrt(z) * theta^2 / (pi/2 - theta)^2 m for theta above 60 degrees;
//  - disparity quantization: z = b f / d with d rounded to 1/8 px (step ~ z^2 / (8 b f));
//  - missing data: grazing surfaces (theta above ~75 degrees), projector shadows (seen by the
//    camera, not lit by the projector 7.5 cm to the camera's +x), ranges outside 0.5-4.5 m,
//    small random holes.
// theta is the angle between the surface normal and the pixel's viewing ray.
//
// Projector shadows are exact for everything the camera sees: the projector sits on the camera's
// x axis with the same orientation, so both share image rows (rectified epipolar geometry), and
// a camera pixel is unlit exactly when a nearer pixel of its row maps to the same or a farther
// projector column (column u - f b / z). Occluders outside the camera's view cast no shadow here.
//
// Randomness: every draw is a hash of (seed, pixel, purpose), so the result depends on the seed
// alone, not on threads or platform (no std:: distributions, whose output is unspecified).

#include <cstdint>
#include <numbers>

#include "core/camera.h"
#include "core/image.h"
#include "sim/rasterizer.h"

namespace bodies {

struct KinectNoiseOptions {
  bool edge_bleeding = true;
  bool lateral_noise = true;
  bool axial_noise = true;
  bool quantization = true;
  bool grazing_dropout = true;
  bool projector_shadows = true;
  bool range_limits = true;
  bool random_holes = true;

  double baseline_m = 0.075;          // projector to IR camera, along the camera's +x
  double disparity_focal_px = 580.0;  // Kinect v1 IR camera focal length at 640x480
  double disparity_step_px = 0.125;   // disparity resolution: 1/8 px (step z^2/348 m at f=580)
  // Nguyen et al. 2012 axial model sigma_z = a + b (z - z0)^2 [+ c / sqrt(z)
  // theta^2/(pi/2-theta)^2].
  double axial_a_m = 0.0012;
  double axial_b_per_m = 0.0019;
  double axial_z0_m = 0.4;
  double axial_angle_c = 0.0001;
  double axial_angle_from_rad = std::numbers::pi / 3;  // the angle term applies above this
  // Lateral model sigma_L = a + b theta / (pi/2 - theta), pixels.
  double lateral_a_px = 0.8;
  double lateral_b_px = 0.035;
  // The sensor matches ~9x9 px correlation windows, so its lateral error is smooth over a few
  // pixels (wavy outlines, as in real frames), not independent per pixel: the jitter field is
  // Gaussian on a grid of this spacing, interpolated bilinearly and rescaled to unit variance.
  double lateral_correlation_px = 4.0;
  double max_incidence_rad = 75.0 * std::numbers::pi / 180;  // grazing: no return above this
  double min_range_m = 0.5;
  double max_range_m = 4.5;
  // Edge bleeding: a pixel takes the depth of the nearest surface within 1..max_bleed_px when it
  // is at least bleed_min_jump_m nearer (a depth discontinuity, not a slanted surface).
  int max_bleed_px = 2;
  double bleed_min_jump_m = 0.05;
  // Random holes: discs of radius up to hole_max_radius_px, hole_density per pixel (about 60 per
  // 640x480 frame at 2e-4).
  double hole_density = 2e-4;
  double hole_max_radius_px = 1.5;

  void Check() const;  // throws InputError("kinect noise options", ...)
};

// Standard deviations of the model (exposed for tests and for weighting residuals).
double KinectAxialSigma(const KinectNoiseOptions& options, double depth_m, double theta_rad);
double KinectLateralSigmaPx(const KinectNoiseOptions& options, double theta_rad);
// Depth step of disparity quantization at depth_m: z^2 step / (b f).
double KinectDepthStep(const KinectNoiseOptions& options, double depth_m);

class KinectNoise {
 public:
  explicit KinectNoise(const KinectNoiseOptions& options = {});

  // Turns `ideal` (depth_m and, when lateral/axial noise or grazing dropout are on, normal:
  // render with RasterizerOptions::render_normals) into sensor depth in millimetres (uint16,
  // 0 = no measurement), the bodies-seq/1 depth format. `camera` is the one `ideal` was rendered
  // with. `depth_mm` is resized to the camera (no allocation once sized).
  void Apply(const RenderBuffers& ideal, const PinholeCamera& camera, std::uint64_t seed,
             Image<std::uint16_t>& depth_mm);

  const KinectNoiseOptions& options() const { return options_; }

 private:
  KinectNoiseOptions options_;
  Image<float> theta_;                    // incidence angle per ideal pixel (radians)
  Image<std::uint8_t> unlit_;             // projector shadow mask of the ideal depth
  Image<Eigen::Vector2f> lateral_nodes_;  // unit normal jitter on the correlation grid
};

}  // namespace bodies
