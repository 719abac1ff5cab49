#include "vision/contour_overlay.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

constexpr int kWidth = 64;
constexpr int kHeight = 48;

int Grey(const Rgb8& p) {
  EXPECT_EQ(p[0], p[1]);
  EXPECT_EQ(p[1], p[2]);
  return p[0];
}

// Columns 0-15 have no data, then depth rises linearly from 1 m (column 16) to 3 m (column 63).
Image<float> RampDepth() {
  Image<float> depth(kWidth, kHeight, 0.0f);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 16; x < kWidth; ++x) depth(x, y) = 1.0f + 2.0f * (x - 16) / (kWidth - 1 - 16);
  }
  return depth;
}

TEST(ContourOverlay, NearDepthIsBrighterAndMissingDepthIsBlack) {
  Image<float> depth = RampDepth();
  depth(40, 5) = std::numeric_limits<float>::quiet_NaN();
  depth(41, 5) = -1.0f;
  OverlayOptions options;
  const Image<Rgb8> overlay = RenderContourOverlay(depth, {}, {}, options);
  ASSERT_EQ(overlay.width(), kWidth);
  ASSERT_EQ(overlay.height(), kHeight);
  for (int x = 17; x < kWidth; ++x) EXPECT_LE(Grey(overlay(x, 20)), Grey(overlay(x - 1, 20))) << x;
  // The ends of the ramp sit at the 2nd and 98th percentiles' greys (within one ramp step).
  EXPECT_GE(Grey(overlay(16, 20)), options.near_grey - 1);
  EXPECT_LE(Grey(overlay(kWidth - 1, 20)), options.far_grey + 1);
  EXPECT_GT(Grey(overlay(kWidth - 1, 20)), 0);  // farthest valid depth is not "no data"
  EXPECT_EQ(Grey(overlay(3, 20)), 0);
  EXPECT_EQ(Grey(overlay(40, 5)), 0);  // NaN
  EXPECT_EQ(Grey(overlay(41, 5)), 0);  // negative
  EXPECT_GT(Grey(overlay(39, 5)), 0);
}

TEST(ContourOverlay, OneFarOutlierDoesNotFlattenTheRange) {
  Image<float> depth = RampDepth();
  depth(63, 47) = 60.0f;  // a flying pixel far behind the scene
  const Image<Rgb8> overlay = RenderContourOverlay(depth, {}, {});
  // The 3 m end of the ramp stays near the far grey rather than mid-grey (60 m would be far).
  EXPECT_LE(Grey(overlay(62, 20)), OverlayOptions{}.far_grey + 6);
  EXPECT_GE(Grey(overlay(16, 20)), OverlayOptions{}.near_grey - 6);
}

TEST(ContourOverlay, ContourPixelsAndSilhouetteDiscsHaveTheirColours) {
  const Image<float> depth = RampDepth();
  OverlayOptions options;
  std::vector<ContourPixel> contour(2);
  contour[0].pixel = {20, 10};
  contour[1].pixel = {30, 30};
  std::vector<SilhouetteVertex> silhouette(2);
  silhouette[0].pixel = {40.0f, 20.0f};
  silhouette[1].pixel = {30.0f, 30.0f};  // on top of a contour pixel: drawn last, wins
  const Image<Rgb8> overlay = RenderContourOverlay(depth, contour, silhouette, options);
  EXPECT_EQ(overlay(20, 10), options.contour_rgb);
  EXPECT_EQ(overlay(30, 30), options.silhouette_rgb);
  EXPECT_EQ(overlay(40, 20), options.silhouette_rgb);
  // A 1.5 px disc covers the 4-neighbours, not pixels 3 px away.
  EXPECT_EQ(overlay(41, 20), options.silhouette_rgb);
  EXPECT_EQ(overlay(40, 19), options.silhouette_rgb);
  EXPECT_EQ(Grey(overlay(43, 20)), Grey(overlay(43, 21)));
  EXPECT_GT(Grey(overlay(43, 20)), 0);
  // Neighbours of a contour pixel keep their grey: contour pixels are single pixels.
  EXPECT_EQ(overlay(21, 10), overlay(21, 11));
  EXPECT_NE(overlay(21, 10), options.contour_rgb);
}

TEST(ContourOverlay, CorrespondenceSegmentsJoinTheirEnds) {
  const Image<float> depth = RampDepth();
  OverlayOptions options;
  const std::vector<OverlaySegment> segments = {{{20.0f, 40.0f}, {50.0f, 40.0f}}};
  const Image<Rgb8> overlay = RenderContourOverlay(depth, {}, {}, options, segments);
  for (int x = 20; x <= 50; ++x) EXPECT_EQ(overlay(x, 40), options.segment_rgb) << x;
  EXPECT_NE(overlay(35, 42), options.segment_rgb);
  EXPECT_NE(overlay(52, 40), options.segment_rgb);
}

TEST(ContourOverlay, PointsOutsideTheImageAreClipped) {
  const Image<float> depth = RampDepth();
  std::vector<ContourPixel> contour(1);
  contour[0].pixel = {-1, 500};
  std::vector<SilhouetteVertex> silhouette(2);
  silhouette[0].pixel = {-100.0f, 20.0f};
  silhouette[1].pixel = {std::numeric_limits<float>::quiet_NaN(), 2.0f};
  const Image<Rgb8> plain = RenderContourOverlay(depth, {}, {});
  const Image<Rgb8> overlay = RenderContourOverlay(depth, contour, silhouette);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) ASSERT_EQ(overlay(x, y), plain(x, y)) << x << "," << y;
  }
}

TEST(ContourOverlay, PngRoundTripKeepsEveryPixel) {
  testing::TempFolder temp;
  std::vector<ContourPixel> contour(1);
  contour[0].pixel = {20, 10};
  std::vector<SilhouetteVertex> silhouette(1);
  silhouette[0].pixel = {40.0f, 20.0f};
  const Image<Rgb8> overlay = RenderContourOverlay(RampDepth(), contour, silhouette);
  const std::string path = temp.File("overlay.png");
  WriteOverlayPng(path, overlay);
  const cv::Mat read = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(read.type(), CV_8UC3);
  ASSERT_EQ(read.cols, kWidth);
  ASSERT_EQ(read.rows, kHeight);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const cv::Vec3b bgr = read.at<cv::Vec3b>(y, x);
      ASSERT_EQ(overlay(x, y), (Rgb8{bgr[2], bgr[1], bgr[0]})) << x << "," << y;
    }
  }
  EXPECT_EQ(temp.Entries(), 1);  // no temporary file left behind
}

TEST(ContourOverlay, WriteFailuresNameTheFile) {
  testing::TempFolder temp;
  const std::string unwritable = temp.File("missing_folder/overlay.png");
  try {
    WriteOverlayPng(unwritable, RenderContourOverlay(RampDepth(), {}, {}));
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(unwritable), std::string::npos) << e.what();
  }
  EXPECT_THROW(WriteOverlayPng(temp.File("empty.png"), Image<Rgb8>()), InputError);
}

TEST(ContourOverlay, OptionsRejectReversedPercentiles) {
  OverlayOptions options;
  options.near_percentile = 0.9;
  options.far_percentile = 0.1;
  EXPECT_THROW(options.Check(), InputError);
}

}  // namespace
}  // namespace bodies
