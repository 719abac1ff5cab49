#include "sim/kinect_noise.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/parallel.h"

namespace bodies {
namespace {

constexpr double kHalfPi = std::numbers::pi / 2;
constexpr double kMillimetresPerMetre = 1000.0;
constexpr std::size_t kRowGrain = 8;  // rows per parallel task

// Streams of random draws, one per effect, so that switching one effect off leaves the others'
// draws unchanged.
enum class Stream : std::uint64_t { kLateral = 1, kAxial = 2, kBleed = 3, kHoles = 4 };

// SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix with good avalanche.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t Draw(std::uint64_t seed, Stream stream, std::uint64_t index) {
  return Mix(Mix(seed ^ Mix(static_cast<std::uint64_t>(stream))) ^ index);
}

// Uniform in [0, 1) from the top 53 bits.
double Uniform(std::uint64_t bits) {
  constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
  return static_cast<double>(bits >> 11) * kTwoToMinus53;
}

// Two independent standard normals (Box-Muller) for draw `index` of a stream.
std::pair<double, double> NormalPair(std::uint64_t seed, Stream stream, std::uint64_t index) {
  const double u1 = 1.0 - Uniform(Draw(seed, stream, 2 * index));  // (0, 1]: log is finite
  const double u2 = Uniform(Draw(seed, stream, 2 * index + 1));
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2 * std::numbers::pi * u2;
  return {r * std::cos(angle), r * std::sin(angle)};
}

// theta^2 / (pi/2 - theta)^2 and theta / (pi/2 - theta), the angle terms of Nguyen et al.; the
// angle is kept short of pi/2 where they diverge (such pixels are dropped as grazing anyway).
double AngleRatio(double theta_rad) {
  constexpr double kMinGap = 1e-3;
  return theta_rad / std::max(kHalfPi - theta_rad, kMinGap);
}

}  // namespace

void KinectNoiseOptions::Check() const {
  const bool ok = baseline_m > 0 && disparity_focal_px > 0 && disparity_step_px > 0 &&
                  axial_a_m >= 0 && axial_b_per_m >= 0 && axial_angle_c >= 0 && lateral_a_px >= 0 &&
                  lateral_b_px >= 0 && max_incidence_rad > 0 && max_incidence_rad <= kHalfPi &&
                  min_range_m >= 0 && max_range_m > min_range_m && lateral_correlation_px >= 1 &&
                  max_bleed_px >= 1 && bleed_min_jump_m > 0 && hole_density >= 0 &&
                  hole_density < 1 && hole_max_radius_px >= 0;
  if (!ok) ThrowInputError("kinect noise options", "values out of range (see kinect_noise.h)");
}

double KinectAxialSigma(const KinectNoiseOptions& o, double depth_m, double theta_rad) {
  // Nguyen, Izadi, Lovell 2012, Eq. for sigma_z(z, theta).
  const double dz = depth_m - o.axial_z0_m;
  double sigma = o.axial_a_m + o.axial_b_per_m * dz * dz;
  if (theta_rad > o.axial_angle_from_rad) {
    const double ratio = AngleRatio(theta_rad);
    sigma += o.axial_angle_c / std::sqrt(depth_m) * ratio * ratio;
  }
  return sigma;
}

double KinectLateralSigmaPx(const KinectNoiseOptions& o, double theta_rad) {
  return o.lateral_a_px + o.lateral_b_px * AngleRatio(theta_rad);
}

double KinectDepthStep(const KinectNoiseOptions& o, double depth_m) {
  // z = b f / d  =>  dz = z^2 / (b f) dd.
  return depth_m * depth_m * o.disparity_step_px / (o.baseline_m * o.disparity_focal_px);
}

KinectNoise::KinectNoise(const KinectNoiseOptions& options) : options_(options) {
  options_.Check();
}

void KinectNoise::Apply(const RenderBuffers& ideal, const PinholeCamera& camera, std::uint64_t seed,
                        Image<std::uint16_t>& depth_mm) {
  const KinectNoiseOptions& o = options_;
  const int width = camera.width;
  const int height = camera.height;
  const Image<float>& depth = ideal.depth_m;
  BODIES_CHECK(depth.width() == width && depth.height() == height, "ideal depth size != camera");
  const bool needs_theta = o.lateral_noise || o.axial_noise || o.grazing_dropout;
  BODIES_CHECK(!needs_theta || (ideal.normal.width() == width && ideal.normal.height() == height),
               "the Kinect model needs normals: render with RasterizerOptions::render_normals");
  if (depth_mm.width() != width || depth_mm.height() != height) depth_mm.Resize(width, height);
  if (theta_.width() != width || theta_.height() != height) theta_.Resize(width, height);
  if (unlit_.width() != width || unlit_.height() != height) unlit_.Resize(width, height);

  // Incidence angle of every rendered pixel, and the projector's shadows, from the ideal frame.
  ParallelFor(height, kRowGrain, [&](std::size_t begin, std::size_t end) {
    for (int y = static_cast<int>(begin); y < static_cast<int>(end); ++y) {
      for (int x = 0; x < width; ++x) {
        float theta = 0.f;
        if (needs_theta && depth(x, y) > 0) {
          const Eigen::Vector3d ray = camera.Unproject(x, y, 1.0).normalized();
          const double cos_theta =
              std::min(1.0, std::abs(ideal.normal(x, y).cast<double>().dot(ray)));
          theta = static_cast<float>(std::acos(cos_theta));
        }
        theta_(x, y) = theta;
      }
      std::uint8_t* unlit = unlit_.row(y);
      std::fill(unlit, unlit + width, std::uint8_t{0});
      if (!o.projector_shadows) continue;
      // The projector at +b on the camera's x axis sees a point of this row at column
      // u - fx b / z. Scanning from the right, a pixel whose projector column is at or right of
      // the smallest column seen so far lies behind a nearer pixel on the projector's ray.
      double min_projector_u = std::numeric_limits<double>::infinity();
      for (int x = width - 1; x >= 0; --x) {
        const float z = depth(x, y);
        if (z <= 0) continue;
        const double projector_u = x - camera.fx * o.baseline_m / z;
        if (projector_u >= min_projector_u) {
          unlit[x] = 1;
        } else {
          min_projector_u = projector_u;
        }
      }
    }
  });

  // Lateral jitter field: independent normals on a grid with lateral_correlation_px spacing.
  const double cell = o.lateral_correlation_px;
  const int nodes_x = static_cast<int>(std::ceil(width / cell)) + 2;
  const int nodes_y = static_cast<int>(std::ceil(height / cell)) + 2;
  if (o.lateral_noise) {
    if (lateral_nodes_.width() != nodes_x || lateral_nodes_.height() != nodes_y) {
      lateral_nodes_.Resize(nodes_x, nodes_y, Eigen::Vector2f::Zero());
    }
    for (int j = 0; j < nodes_y; ++j) {
      for (int i = 0; i < nodes_x; ++i) {
        const auto [nx, ny] =
            NormalPair(seed, Stream::kLateral, static_cast<std::uint64_t>(j) * nodes_x + i);
        lateral_nodes_(i, j) = {static_cast<float>(nx), static_cast<float>(ny)};
      }
    }
  }

  const double bf = o.baseline_m * o.disparity_focal_px;
  ParallelFor(height, kRowGrain, [&](std::size_t begin, std::size_t end) {
    for (int y = static_cast<int>(begin); y < static_cast<int>(end); ++y) {
      std::uint16_t* out = depth_mm.row(y);
      for (int x = 0; x < width; ++x) {
        const std::uint64_t pixel = static_cast<std::uint64_t>(y) * width + x;
        int sx = x;
        int sy = y;
        if (o.lateral_noise) {
          const double sigma =
              depth(x, y) > 0 ? KinectLateralSigmaPx(o, theta_(x, y)) : o.lateral_a_px;
          const double gx = x / cell;
          const double gy = y / cell;
          const int i = static_cast<int>(gx);
          const int j = static_cast<int>(gy);
          const double fx = gx - i;
          const double fy = gy - j;
          const double w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy,
                       w11 = fx * fy;
          // Bilinear weights of independent unit normals: divide by their norm for unit variance.
          const double unit = 1.0 / std::sqrt(w00 * w00 + w10 * w10 + w01 * w01 + w11 * w11);
          const Eigen::Vector2d jitter =
              (w00 * lateral_nodes_(i, j) + w10 * lateral_nodes_(i + 1, j) +
               w01 * lateral_nodes_(i, j + 1) + w11 * lateral_nodes_(i + 1, j + 1))
                  .cast<double>() *
              (unit * sigma);
          sx = std::clamp(static_cast<int>(std::lround(x + jitter.x())), 0, width - 1);
          sy = std::clamp(static_cast<int>(std::lround(y + jitter.y())), 0, height - 1);
        }
        if (o.edge_bleeding) {
          const int radius = 1 + static_cast<int>(Draw(seed, Stream::kBleed, pixel) %
                                                  static_cast<std::uint64_t>(o.max_bleed_px));
          const float own = depth(sx, sy);
          const double threshold =
              own > 0 ? own - o.bleed_min_jump_m : std::numeric_limits<double>::infinity();
          int bx = sx, by = sy;
          double nearest = threshold;
          for (int dy = -radius; dy <= radius; ++dy) {
            const int ny = sy + dy;
            if (ny < 0 || ny >= height) continue;
            for (int dx = -radius; dx <= radius; ++dx) {
              const int nx = sx + dx;
              if (nx < 0 || nx >= width) continue;
              const float z = depth(nx, ny);
              if (z > 0 && z < nearest) {
                nearest = z;
                bx = nx;
                by = ny;
              }
            }
          }
          sx = bx;
          sy = by;
        }
        double z = depth(sx, sy);
        const double theta = theta_(sx, sy);
        if (z <= 0 || (o.grazing_dropout && theta > o.max_incidence_rad) ||
            (o.projector_shadows && unlit_(sx, sy) != 0)) {
          out[x] = 0;
          continue;
        }
        if (o.axial_noise) {
          // One Box-Muller pair serves two neighbouring pixels (its two outputs are independent).
          const auto pair = NormalPair(seed, Stream::kAxial, pixel / 2);
          z += KinectAxialSigma(o, z, theta) * ((pixel & 1) == 0 ? pair.first : pair.second);
        }
        if (o.quantization) {
          // The sensor measures disparity d = b f / z in steps of disparity_step_px.
          const double steps = std::round(bf / z / o.disparity_step_px);
          z = steps > 0 ? bf / (steps * o.disparity_step_px) : 0.0;
        }
        const double mm = std::round(z * kMillimetresPerMetre);
        const bool out_of_range = o.range_limits && (z < o.min_range_m || z > o.max_range_m);
        out[x] = (out_of_range || mm < 1 || mm > std::numeric_limits<std::uint16_t>::max())
                     ? std::uint16_t{0}
                     : static_cast<std::uint16_t>(mm);
      }
    }
  });

  if (!o.random_holes) return;
  // Holes: a fixed number of discs per frame, drawn serially (there are only tens of them).
  const auto holes = static_cast<std::uint64_t>(std::lround(o.hole_density * width * height));
  for (std::uint64_t h = 0; h < holes; ++h) {
    const double cx = Uniform(Draw(seed, Stream::kHoles, 3 * h)) * width;
    const double cy = Uniform(Draw(seed, Stream::kHoles, 3 * h + 1)) * height;
    const double r = Uniform(Draw(seed, Stream::kHoles, 3 * h + 2)) * o.hole_max_radius_px;
    const int x0 = std::max(0, static_cast<int>(std::floor(cx - r)));
    const int x1 = std::min(width - 1, static_cast<int>(std::ceil(cx + r)));
    const int y0 = std::max(0, static_cast<int>(std::floor(cy - r)));
    const int y1 = std::min(height - 1, static_cast<int>(std::ceil(cy + r)));
    const int centre_x = std::min(width - 1, static_cast<int>(cx));
    const int centre_y = std::min(height - 1, static_cast<int>(cy));
    depth_mm(centre_x, centre_y) = 0;  // a hole is at least one pixel
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        if (std::hypot(x - cx, y - cy) <= r) depth_mm(x, y) = 0;
      }
    }
  }
}

}  // namespace bodies
