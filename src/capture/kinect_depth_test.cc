#include "capture/kinect_depth.h"

#include <gtest/gtest.h>

#include <cmath>

namespace bodies {
namespace {

TEST(KinectDepth, NoMeasurementIsZeroBothWays) {
  EXPECT_EQ(KinectRawToMm(kKinectNoDepthRaw), 0);
  EXPECT_EQ(KinectMmToRaw(0), kKinectNoDepthRaw);
}

// The model is libfreenect's; the OpenKinect wiki's fit to one measured Kinect,
// z = 1 / (3.3309495161 - 0.0030711016 raw) m, agrees within 6 % over 0.6-4 m (5.2 % at most,
// near 0.6 m: the nominal constant shift is not that device's).
TEST(KinectDepth, AgreesWithTheMeasuredKinectCurve) {
  for (int raw = 500; raw <= 1050; raw += 25) {
    const double fitted_mm = 1000.0 / (3.3309495161 - 0.0030711016 * raw);
    const double mm = KinectRawToMm(static_cast<std::uint16_t>(raw));
    if (fitted_mm < 600 || fitted_mm > 4000) continue;
    EXPECT_NEAR(mm, fitted_mm, 0.06 * fitted_mm) << "raw " << raw;
  }
}

// A depth becomes the raw value nearest to it, and back within half a raw step (the Kinect's
// quantization: about 3 mm at 1 m, 30 mm at 3.5 m).
TEST(KinectDepth, MmToRawIsTheNearestRawValue) {
  for (int mm = 500; mm <= 4500; mm += 7) {
    const std::uint16_t raw = KinectMmToRaw(static_cast<std::uint16_t>(mm));
    ASSERT_NE(raw, kKinectNoDepthRaw) << mm;
    const int back = KinectRawToMm(raw);
    const int below = KinectRawToMm(static_cast<std::uint16_t>(raw - 1));
    const int above = KinectRawToMm(static_cast<std::uint16_t>(raw + 1));
    EXPECT_LE(std::abs(back - mm), std::abs(below - mm)) << mm;
    EXPECT_LE(std::abs(back - mm), std::abs(above - mm)) << mm;
  }
}

TEST(KinectDepth, DepthCameraHasTheZeroPlaneFocalLength) {
  const PinholeCamera camera = KinectDepthCamera();
  EXPECT_EQ(camera.width, 640);
  EXPECT_EQ(camera.height, 480);
  EXPECT_NEAR(camera.fx, 575.8, 0.05);
  EXPECT_EQ(camera.fx, camera.fy);
  EXPECT_EQ(camera.cx, 319.5);
  EXPECT_EQ(camera.cy, 239.5);
}

}  // namespace
}  // namespace bodies
