#include "capture/kinect_depth.h"

#include <cmath>
#include <cstdlib>

namespace bodies {
namespace {

constexpr double kParameterCoefficient = 4;  // registration.c's constants
constexpr double kShiftScale = 10;
constexpr double kS2dConstOffset = 0.375;
constexpr int kMaxRaw = 2046;

double RawToMmExact(int raw, const KinectZeroPlane& plane) {
  const double fixed_ref_x =
      (raw - kParameterCoefficient * plane.const_shift) / kParameterCoefficient - kS2dConstOffset;
  const double metric = fixed_ref_x * plane.reference_pixel_size;
  return kShiftScale * (metric * plane.reference_distance / (plane.emitter_distance - metric) +
                        plane.reference_distance);
}

}  // namespace

std::uint16_t KinectRawToMm(std::uint16_t raw, const KinectZeroPlane& plane) {
  if (raw == kKinectNoDepthRaw || raw > kMaxRaw) return 0;
  const double mm = RawToMmExact(raw, plane);
  // Beyond the emitter distance the model's denominator turns negative: no depth.
  if (!(mm > 0) || mm > 65535) return 0;
  return static_cast<std::uint16_t>(mm);
}

std::uint16_t KinectMmToRaw(std::uint16_t mm, const KinectZeroPlane& plane) {
  if (mm == 0) return kKinectNoDepthRaw;
  // The inverse of RawToMmExact, then the nearest raw value by the truncated table itself.
  const double q = mm / kShiftScale - plane.reference_distance;
  const double metric = plane.emitter_distance * q / (plane.reference_distance + q);
  const double fixed_ref_x = metric / plane.reference_pixel_size;
  const double raw = kParameterCoefficient * (fixed_ref_x + kS2dConstOffset + plane.const_shift);
  if (!(raw >= 0) || raw > kMaxRaw) return kKinectNoDepthRaw;
  int best = static_cast<int>(std::lround(raw));
  int best_error = 1 << 30;
  for (int candidate = best - 1; candidate <= best + 1; ++candidate) {
    if (candidate < 0 || candidate > kMaxRaw) continue;
    const int converted = KinectRawToMm(static_cast<std::uint16_t>(candidate), plane);
    if (converted == 0) continue;
    const int error = std::abs(converted - mm);
    if (error < best_error) {
      best_error = error;
      best = candidate;
    }
  }
  return best_error == 1 << 30 ? kKinectNoDepthRaw : static_cast<std::uint16_t>(best);
}

PinholeCamera KinectDepthCamera(const KinectZeroPlane& plane) {
  PinholeCamera camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = plane.reference_distance / (2 * plane.reference_pixel_size);
  camera.cx = 319.5;
  camera.cy = 239.5;
  return camera;
}

}  // namespace bodies
