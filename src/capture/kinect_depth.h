#pragma once

// The Kinect v1's raw depth: 11-bit disparity "shift" values (2047 = no measurement), and the
// nominal intrinsics of its IR (depth) camera at 640x480. libfreenect converts with each
// device's own calibration (FREENECT_DEPTH_MM); its fake device (fakenect) serves only the raw
// values of a dump, which these nominal constants convert (freenect_source.h).

#include <cstdint>

#include "core/camera.h"

namespace bodies {

inline constexpr std::uint16_t kKinectNoDepthRaw = 2047;

// libfreenect's raw-to-mm model (src/registration.c, freenect_raw_to_mm) with its default zero
// plane (the values registration.c falls back to when a device reports none):
//   mm = 10 (d_ref q / (e - q) + d_ref),   q = p ((raw - 4 c) / 4 - 0.375)
// d_ref = 120 (zero plane distance), p = 0.1042 (zero plane pixel size), e = 7.5 (IR camera to
// emitter), c = 200 (the constant shift OpenNI's PS1080 driver assumes).
struct KinectZeroPlane {
  double reference_distance = 120.0;
  double reference_pixel_size = 0.1042;
  double emitter_distance = 7.5;
  double const_shift = 200.0;
};

// Millimetres of a raw value, truncated as libfreenect's uint16 table is; 0 for
// kKinectNoDepthRaw and for raw values that fall outside (0, 65535] mm.
std::uint16_t KinectRawToMm(std::uint16_t raw, const KinectZeroPlane& plane = {});
// The raw value whose millimetres are closest to `mm` (kKinectNoDepthRaw for 0 or a depth the
// 11 bits cannot hold): what a Kinect would have sent for a surface at that depth.
std::uint16_t KinectMmToRaw(std::uint16_t mm, const KinectZeroPlane& plane = {});

// The IR camera at 640x480: f = d_ref / (2 p) = 575.8 px (the zero plane's pixel size is for
// the 1280x1024 sensor, binned 2x2; libfreenect's freenect_camera_to_world), centre (319.5,
// 239.5).
PinholeCamera KinectDepthCamera(const KinectZeroPlane& plane = {});

}  // namespace bodies
