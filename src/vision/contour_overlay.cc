#include "vision/contour_overlay.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace bodies {
namespace {

// cv::line and cv::circle take fixed-point coordinates with this many fractional bits, so that
// sub-pixel silhouette points (means of boundary pixels) are drawn where they are.
constexpr int kShiftBits = 4;
constexpr double kFixedPointScale = 1 << kShiftBits;
// Image<Rgb8> is viewed as a CV_8UC3 matrix: its pixels must be 3 packed bytes.
static_assert(sizeof(Rgb8) == 3);

bool IsValidDepth(float z) { return std::isfinite(z) && z > 0.0f; }

cv::Point FixedPoint(const Eigen::Vector2f& p) {
  return {static_cast<int>(std::lround(p.x() * kFixedPointScale)),
          static_cast<int>(std::lround(p.y() * kFixedPointScale))};
}

cv::Scalar ToScalar(const Rgb8& rgb) { return {1.0 * rgb[0], 1.0 * rgb[1], 1.0 * rgb[2]}; }

// The value at `fraction` of the sorted `values` (nearest rank); reorders them.
float Percentile(std::vector<float>& values, double fraction) {
  const auto rank =
      static_cast<std::ptrdiff_t>(std::lround(fraction * static_cast<double>(values.size() - 1)));
  std::nth_element(values.begin(), values.begin() + rank, values.end());
  return values[static_cast<std::size_t>(rank)];
}

void DrawGreyDepth(const Image<float>& depth_m, const OverlayOptions& options,
                   Image<Rgb8>& overlay) {
  std::vector<float> valid;
  valid.reserve(depth_m.size());
  for (std::size_t i = 0; i < depth_m.size(); ++i) {
    if (IsValidDepth(depth_m.data()[i])) valid.push_back(depth_m.data()[i]);
  }
  if (valid.empty()) return;  // all black
  const float near_m = Percentile(valid, options.near_percentile);
  const float far_m = Percentile(valid, options.far_percentile);
  const double span_m = std::max(static_cast<double>(far_m - near_m), 0.0);
  const double grey_span = static_cast<double>(options.far_grey) - options.near_grey;
  for (int y = 0; y < depth_m.height(); ++y) {
    const float* in = depth_m.row(y);
    Rgb8* out = overlay.row(y);
    for (int x = 0; x < depth_m.width(); ++x) {
      if (!IsValidDepth(in[x])) continue;
      // A flat scene (span 0) is all near grey.
      const double t = span_m > 0 ? std::clamp((in[x] - near_m) / span_m, 0.0, 1.0) : 0.0;
      const auto grey = static_cast<std::uint8_t>(std::lround(options.near_grey + t * grey_span));
      out[x] = {grey, grey, grey};
    }
  }
}

}  // namespace

void OverlayOptions::Check() const {
  if (!(near_percentile >= 0 && near_percentile <= far_percentile && far_percentile <= 1)) {
    ThrowInputError("OverlayOptions", "need 0 <= near_percentile <= far_percentile <= 1");
  }
  if (!(silhouette_radius_px >= 0 && std::isfinite(silhouette_radius_px)) ||
      segment_thickness_px < 1) {
    ThrowInputError("OverlayOptions",
                    "need silhouette_radius_px >= 0 and segment_thickness_px >= 1");
  }
}

Image<Rgb8> RenderContourOverlay(const Image<float>& depth_m,
                                 std::span<const ContourPixel> depth_contour,
                                 std::span<const SilhouetteVertex> silhouette,
                                 const OverlayOptions& options,
                                 std::span<const OverlaySegment> correspondences) {
  options.Check();
  Image<Rgb8> overlay(depth_m.width(), depth_m.height(), Rgb8{0, 0, 0});
  if (overlay.empty()) return overlay;
  DrawGreyDepth(depth_m, options, overlay);

  // A view of the overlay's pixels for OpenCV's clipped, anti-alias-free drawing; the channels
  // stay in our RGB order because the colours are given in that order too.
  cv::Mat view(overlay.height(), overlay.width(), CV_8UC3, overlay.data());
  for (const OverlaySegment& s : correspondences) {
    if (!s.from.allFinite() || !s.to.allFinite()) continue;
    cv::line(view, FixedPoint(s.from), FixedPoint(s.to), ToScalar(options.segment_rgb),
             options.segment_thickness_px, cv::LINE_8, kShiftBits);
  }
  for (const ContourPixel& c : depth_contour) {
    if (overlay.InBounds(c.pixel.x(), c.pixel.y()))
      overlay(c.pixel.x(), c.pixel.y()) = options.contour_rgb;
  }
  const int radius = static_cast<int>(std::lround(options.silhouette_radius_px * kFixedPointScale));
  for (const SilhouetteVertex& s : silhouette) {
    if (!s.pixel.allFinite()) continue;
    cv::circle(view, FixedPoint(s.pixel), radius, ToScalar(options.silhouette_rgb), cv::FILLED,
               cv::LINE_8, kShiftBits);
  }
  return overlay;
}

void WriteOverlayPng(const std::string& path, const Image<Rgb8>& image) {
  if (image.empty()) ThrowInputError(path, "empty overlay image");
  // imencode expects BGR. The view only reads the pixels.
  const cv::Mat rgb(image.height(), image.width(), CV_8UC3, const_cast<Rgb8*>(image.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<unsigned char> encoded;
  bool ok = false;
  try {
    ok = cv::imencode(".png", bgr, encoded);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) ThrowInputError(path, "PNG encoding failed");
  WriteFileAtomically(path, std::string(encoded.begin(), encoded.end()));
}

}  // namespace bodies
