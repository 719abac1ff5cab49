#include "vision/region_gradient.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace bodies {
namespace {

// Gaussian support in sigmas (OpenCV's own choice for float images is about 4 sigma a side).
constexpr double kKernelSigmas = 3.0;
// 3x3 Sobel sums 8 times the central difference per pixel; scale it back to per-pixel units.
constexpr double kSobelScale = 1.0 / 8.0;
constexpr int kSobelAperture = 3;

}  // namespace

void RegionGradient::Compute(const Image<float>& region, std::span<const Eigen::Vector2i> pixels,
                             double sigma_px) {
  if (pixels.empty()) return;
  int x0 = region.width(), y0 = region.height(), x1 = -1, y1 = -1;
  for (const Eigen::Vector2i& p : pixels) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  const int radius = static_cast<int>(std::ceil(kKernelSigmas * sigma_px));
  const int ksize = 2 * radius + 1;
  // The blur needs `radius` pixels of context around the Sobel's input, the Sobel one more.
  const int margin = radius + 1;
  roi_x_ = std::max(0, x0 - margin);
  roi_y_ = std::max(0, y0 - margin);
  const int roi_w = std::min(region.width(), x1 + margin + 1) - roi_x_;
  const int roi_h = std::min(region.height(), y1 + margin + 1) - roi_y_;
  if (blurred_.width() < roi_w || blurred_.height() < roi_h) {
    blurred_.Resize(region.width(), region.height());
    gradient_x_.Resize(region.width(), region.height());
    gradient_y_.Resize(region.width(), region.height());
  }
  const cv::Mat full(region.height(), region.width(), CV_32F, const_cast<float*>(region.data()));
  const cv::Mat source = full(cv::Rect(roi_x_, roi_y_, roi_w, roi_h));
  // Our buffers, used as roi_w x roi_h images with the buffer's row stride.
  const auto step = static_cast<std::size_t>(blurred_.width()) * sizeof(float);
  cv::Mat blurred(roi_h, roi_w, CV_32F, blurred_.data(), step);
  cv::Mat gx(roi_h, roi_w, CV_32F, gradient_x_.data(), step);
  cv::Mat gy(roi_h, roi_w, CV_32F, gradient_y_.data(), step);
  // BORDER_REPLICATE: the region continues past the box edge as it is there (outside the
  // image, too: a person cut by the image border has no boundary there).
  cv::GaussianBlur(source, blurred, cv::Size(ksize, ksize), sigma_px, sigma_px,
                   cv::BORDER_REPLICATE);
  cv::Sobel(blurred, gx, CV_32F, 1, 0, kSobelAperture, kSobelScale, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(blurred, gy, CV_32F, 0, 1, kSobelAperture, kSobelScale, 0.0, cv::BORDER_REPLICATE);
}

Eigen::Vector2f RegionGradient::OutwardNormal(const Eigen::Vector2i& pixel,
                                              float min_magnitude) const {
  const int x = pixel.x() - roi_x_;
  const int y = pixel.y() - roi_y_;
  if (!gradient_x_.InBounds(x, y)) return Eigen::Vector2f::Zero();
  const Eigen::Vector2f gradient(gradient_x_(x, y), gradient_y_(x, y));
  const float magnitude = gradient.norm();
  if (!(magnitude > min_magnitude)) return Eigen::Vector2f::Zero();
  return -gradient / magnitude;
}

}  // namespace bodies
