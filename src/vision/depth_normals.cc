#include "vision/depth_normals.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace bodies {
namespace {

// Below this relative determinant of the centred offset moments the window's samples lie
// nearly on a line (a one-pixel-wide strip): no plane can be fitted.
constexpr double kMinRelativeDeterminant = 0.05;

Eigen::Vector3f OrientTowardsCamera(const Eigen::Vector3f& normal, const Eigen::Vector3f& point) {
  return normal.dot(point) > 0.0f ? Eigen::Vector3f(-normal) : normal;
}

// cv::Mat header over an image's pixels (no copy).
cv::Mat View(Image<Eigen::Vector3f>& image) {
  return {image.height(), image.width(), CV_32FC3, image.data()};
}
cv::Mat View(Image<float>& image) {
  return {image.height(), image.width(), CV_32FC1, image.data()};
}
cv::Mat View(const Image<Eigen::Vector3f>& image) {
  return {image.height(), image.width(), CV_32FC3, const_cast<Eigen::Vector3f*>(image.data())};
}
cv::Mat View(const Image<float>& image) {
  return {image.height(), image.width(), CV_32FC1, const_cast<float*>(image.data())};
}

}  // namespace

void NormalOptions::Check() const {
  if (window_radius_px < 1 || window_radius_px > 15) {
    ThrowInputError("normal options", "window_radius_px must be in [1, 15]");
  }
  if (!(max_depth_jump_m > 0.0f && max_depth_jump_per_m2 >= 0.0f)) {
    ThrowInputError("normal options",
                    "max_depth_jump_m must be > 0 and max_depth_jump_per_m2 >= 0");
  }
  if (!(min_support_fraction > 0.0f && min_support_fraction <= 1.0f)) {
    ThrowInputError("normal options", "min_support_fraction must be in (0, 1]");
  }
}

NormalEstimator::NormalEstimator(const NormalOptions& options) : options_(options) {
  options_.Check();
  const int side = 2 * options_.window_radius_px + 1;
  min_support_ = std::max(3, static_cast<int>(std::ceil(options_.min_support_fraction *
                                                        static_cast<float>(side * side))));
  ramp_.resize(static_cast<std::size_t>(side));
  ones_.assign(static_cast<std::size_t>(side), 1.0f);
  for (int i = 0; i < side; ++i)
    ramp_[static_cast<std::size_t>(i)] = static_cast<float>(i - options_.window_radius_px);
}

Eigen::Vector3f NormalEstimator::NormalAt(const OrganizedPoints& points, int x, int y) const {
  const Image<float>& depth = points.depth_m();
  const Image<Eigen::Vector3f>& cloud = points.points();
  if (!depth.InBounds(x, y)) return Eigen::Vector3f::Zero();
  const float z_centre = depth(x, y);
  if (!(z_centre > 0.0f)) return Eigen::Vector3f::Zero();
  const Eigen::Vector3f centre = cloud(x, y);
  const float jump = DepthJumpThreshold(options_, z_centre);
  const int r = options_.window_radius_px;
  const int x0 = std::max(0, x - r);
  const int x1 = std::min(depth.width() - 1, x + r);
  const int y0 = std::max(0, y - r);
  const int y1 = std::min(depth.height() - 1, y + r);

  // Moments of the offsets (du, dv) and of the points relative to the centre (Delta), which
  // keeps the float sums small. Each row is summed first (branch-free, with a 0/1 weight for
  // "same surface"), then folded in with its dv: fewer operations per sample.
  float count = 0, su = 0, sv = 0, suu = 0, suv = 0, svv = 0;
  Eigen::Vector3f s_delta = Eigen::Vector3f::Zero();
  Eigen::Vector3f su_delta = Eigen::Vector3f::Zero();
  Eigen::Vector3f sv_delta = Eigen::Vector3f::Zero();
  for (int yy = y0; yy <= y1; ++yy) {
    const float* z_row = depth.row(yy);
    const Eigen::Vector3f* p_row = cloud.row(yy);
    float row_count = 0, row_su = 0, row_suu = 0;
    Eigen::Vector3f row_delta = Eigen::Vector3f::Zero();
    Eigen::Vector3f row_su_delta = Eigen::Vector3f::Zero();
    for (int xx = x0; xx <= x1; ++xx) {
      const float z = z_row[xx];
      const float weight = (z > 0.0f && std::abs(z - z_centre) <= jump) ? 1.0f : 0.0f;
      const float du = weight * static_cast<float>(xx - x);
      const Eigen::Vector3f delta = weight * (p_row[xx] - centre);
      row_count += weight;
      row_su += du;
      row_suu += du * du;
      row_delta += delta;
      row_su_delta += du * delta;
    }
    const auto dv = static_cast<float>(yy - y);
    count += row_count;
    su += row_su;
    sv += dv * row_count;
    suu += row_suu;
    suv += dv * row_su;
    svv += dv * dv * row_count;
    s_delta += row_delta;
    su_delta += row_su_delta;
    sv_delta += dv * row_delta;
  }
  if (count < static_cast<float>(min_support_)) return Eigen::Vector3f::Zero();
  // Centred normal equations of the affine fit: [Cuu Cuv; Cuv Cvv] [T_u; T_v] = [Cu; Cv].
  const float inv_count = 1.0f / count;
  const float cuu = suu - su * su * inv_count;
  const float cuv = suv - su * sv * inv_count;
  const float cvv = svv - sv * sv * inv_count;
  const Eigen::Vector3f cu = su_delta - su * inv_count * s_delta;
  const Eigen::Vector3f cv = sv_delta - sv * inv_count * s_delta;
  const float det = cuu * cvv - cuv * cuv;
  if (!(det > kMinRelativeDeterminant * cuu * cvv) || !(cuu > 0.0f)) return Eigen::Vector3f::Zero();
  // T_u and T_v up to the common positive factor 1 / det.
  const Eigen::Vector3f tangent_u = cvv * cu - cuv * cv;
  const Eigen::Vector3f tangent_v = cuu * cv - cuv * cu;
  const Eigen::Vector3f normal = tangent_v.cross(tangent_u);
  const float norm = normal.norm();
  if (!(norm > 0.0f) || !std::isfinite(norm)) return Eigen::Vector3f::Zero();
  return OrientTowardsCamera(normal / norm, centre);
}

void NormalEstimator::ComputeAt(const OrganizedPoints& points,
                                std::span<const Eigen::Vector2i> pixels,
                                std::vector<Eigen::Vector3f>* normals) const {
  BODIES_CHECK(normals != nullptr, "null output");
  normals->resize(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    (*normals)[i] = NormalAt(points, pixels[i].x(), pixels[i].y());
  }
}

void NormalEstimator::ComputeAll(const OrganizedPoints& points, Image<Eigen::Vector3f>* normals) {
  BODIES_CHECK(normals != nullptr, "null output");
  const int width = points.width();
  const int height = points.height();
  if (normals->width() != width || normals->height() != height) {
    normals->Resize(width, height);
    sum_du_point_.Resize(width, height);
    sum_dv_point_.Resize(width, height);
    window_min_z_.Resize(width, height);
    window_max_z_.Resize(width, height);
  }
  const int r = options_.window_radius_px;
  const int side = 2 * r + 1;
  const cv::Mat ramp(side, 1, CV_32F, ramp_.data());
  const cv::Mat ones(side, 1, CV_32F, ones_.data());

  // Complete, depth-continuous windows: sum du = sum dv = sum du dv = 0 and the moments of du
  // and dv are equal, so T_u and T_v are proportional to these two separable correlations.
  const cv::Mat cloud = View(points.points());
  cv::Mat sum_du = View(sum_du_point_);
  cv::Mat sum_dv = View(sum_dv_point_);
  cv::sepFilter2D(cloud, sum_du, CV_32F, ramp, ones, cv::Point(-1, -1), 0.0, cv::BORDER_CONSTANT);
  cv::sepFilter2D(cloud, sum_dv, CV_32F, ones, ramp, cv::Point(-1, -1), 0.0, cv::BORDER_CONSTANT);
  // Window minimum and maximum depth; outside the image counts as missing (0), so windows that
  // cross the border take the per-pixel path.
  const cv::Mat depth = View(points.depth_m());
  cv::Mat min_z = View(window_min_z_);
  cv::Mat max_z = View(window_max_z_);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(side, side));
  cv::erode(depth, min_z, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0.0));
  cv::dilate(depth, max_z, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0.0));

  for (int y = 0; y < height; ++y) {
    const float* z_row = points.depth_m().row(y);
    const float* min_row = window_min_z_.row(y);
    const float* max_row = window_max_z_.row(y);
    const Eigen::Vector3f* p_row = points.points().row(y);
    const Eigen::Vector3f* du_row = sum_du_point_.row(y);
    const Eigen::Vector3f* dv_row = sum_dv_point_.row(y);
    Eigen::Vector3f* n_row = normals->row(y);
    for (int x = 0; x < width; ++x) {
      const float z = z_row[x];
      if (!(z > 0.0f)) {
        n_row[x] = Eigen::Vector3f::Zero();
        continue;
      }
      const float jump = DepthJumpThreshold(options_, z);
      if (min_row[x] > 0.0f && z - min_row[x] <= jump && max_row[x] - z <= jump) {
        const Eigen::Vector3f normal = dv_row[x].cross(du_row[x]);
        const float norm = normal.norm();
        n_row[x] =
            norm > 0.0f ? OrientTowardsCamera(normal / norm, p_row[x]) : Eigen::Vector3f::Zero();
      } else {
        n_row[x] = NormalAt(points, x, y);
      }
    }
  }
}

}  // namespace bodies
