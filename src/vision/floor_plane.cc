#include "vision/floor_plane.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "core/error.h"

namespace bodies {
namespace {

// Three sample points closer than this (cross product norm, m^2) give no usable plane.
constexpr float kMinTriangleArea2 = 1e-6f;

}  // namespace

void FloorPlaneOptions::Check() const {
  if (!(up_in_camera.norm() > 0.0f) || !up_in_camera.allFinite()) {
    ThrowInputError("floor options", "up_in_camera must be a finite non-zero vector");
  }
  if (!(max_tilt_rad > 0.0f && max_tilt_rad < 1.5f)) {
    ThrowInputError("floor options", "max_tilt_rad must be in (0, 1.5)");
  }
  if (!(min_camera_height_m >= 0.0f && max_camera_height_m > min_camera_height_m)) {
    ThrowInputError("floor options", "camera height range must be 0 <= min < max");
  }
  if (!(inlier_distance_m > 0.0f))
    ThrowInputError("floor options", "inlier_distance_m must be > 0");
  if (!(max_roll_rad > 0.0f && max_roll_rad <= max_tilt_rad))
    ThrowInputError("floor options", "max_roll_rad must be in (0, max_tilt_rad]");
  if (!(min_depth_span_m >= 0.0f && min_row_span_fraction >= 0.0f && min_row_span_fraction <= 1))
    ThrowInputError("floor options", "min_depth_span_m >= 0, min_row_span_fraction in [0, 1]");
  if (!(below_floor_m > 0.0f && max_below_fraction >= 0.0f && max_below_fraction <= 1.0f))
    ThrowInputError("floor options", "below_floor_m > 0 and max_below_fraction in [0, 1]");
  if (ransac_iterations < 1 || sample_stride_px < 1 || refine_stride_px < 1 ||
      refine_iterations < 0 || min_inliers < 3) {
    ThrowInputError(
        "floor options",
        "ransac_iterations, sample_stride_px, refine_stride_px >= 1, refine_iterations >= 0, "
        "min_inliers >= 3");
  }
  if (!(ransac_confidence > 0.0 && ransac_confidence < 1.0)) {
    ThrowInputError("floor options", "ransac_confidence must be in (0, 1)");
  }
}

FloorPlaneFinder::FloorPlaneFinder(const FloorPlaneOptions& options) : options_(options) {
  options_.Check();
  options_.up_in_camera.normalize();
}

FloorPlane FloorPlaneFinder::Find(const OrganizedPoints& points) {
  FloorPlane best;
  sample_x_.clear();
  sample_y_.clear();
  sample_z_.clear();
  int valid = 0;
  for (int y = 0; y < points.height(); ++y) {
    const float* z_row = points.depth_m().row(y);
    for (int x = 0; x < points.width(); ++x) valid += z_row[x] > 0.0f ? 1 : 0;
  }
  if (valid < options_.min_inliers) {
    best.status = FloorStatus::kTooFewPoints;
    return best;
  }
  const int stride = options_.sample_stride_px;
  for (int y = 0; y < points.height(); y += stride) {
    for (int x = 0; x < points.width(); x += stride) {
      if (!points.IsValid(x, y)) continue;
      const Eigen::Vector3f& p = points.points()(x, y);
      sample_x_.push_back(p.x());
      sample_y_.push_back(p.y());
      sample_z_.push_back(p.z());
    }
  }
  const int samples = static_cast<int>(sample_x_.size());
  if (samples < 3) {
    best.status = FloorStatus::kTooFewPoints;
    return best;
  }
  const float cos_max_tilt = std::cos(options_.max_tilt_rad);
  const float sin_max_roll = std::sin(options_.max_roll_rad);

  // Hypotheses are drawn from the sample points whose local surface could be the floor: a floor
  // seen as a strip along the image's bottom (a wall close behind the person) holds ~10 % of the
  // points, and three uniform draws all land on it once in ~1000, beyond the iteration budget.
  // The local normal is the cross product of central differences half a stride wide.
  candidates_.clear();
  const int h = std::max(1, stride / 2);
  for (int y = 0, index = 0; y < points.height(); y += stride) {
    for (int x = 0; x < points.width(); x += stride) {
      if (!points.IsValid(x, y)) continue;
      const int here = index++;
      if (x < h || y < h || x + h >= points.width() || y + h >= points.height()) continue;
      if (!points.IsValid(x - h, y) || !points.IsValid(x + h, y) || !points.IsValid(x, y - h) ||
          !points.IsValid(x, y + h)) {
        continue;
      }
      const Eigen::Vector3f dx = points.points()(x + h, y) - points.points()(x - h, y);
      const Eigen::Vector3f dy = points.points()(x, y + h) - points.points()(x, y - h);
      const Eigen::Vector3f normal = dx.cross(dy);
      const float norm = normal.norm();
      if (norm > 0.0f && std::abs(normal.dot(options_.up_in_camera)) >= cos_max_tilt * norm) {
        candidates_.push_back(here);
      }
    }
  }
  const int candidate_count = static_cast<int>(candidates_.size());
  if (candidate_count < 3) {
    best.status = FloorStatus::kNoFloor;
    return best;
  }

  std::mt19937 rng(options_.seed);
  std::uniform_int_distribution<int> pick_candidate(0, candidate_count - 1);
  const auto pick = [&](std::mt19937& engine) {
    return candidates_[static_cast<std::size_t>(pick_candidate(engine))];
  };
  const float band = options_.inlier_distance_m;
  int best_score = 0;
  int needed_iterations = options_.ransac_iterations;
  const double log_miss = std::log(1.0 - options_.ransac_confidence);
  for (int iteration = 0; iteration < std::min(needed_iterations, options_.ransac_iterations);
       ++iteration) {
    const int i0 = pick(rng), i1 = pick(rng), i2 = pick(rng);
    const Eigen::Vector3f p0(sample_x_[i0], sample_y_[i0], sample_z_[i0]);
    const Eigen::Vector3f p1(sample_x_[i1], sample_y_[i1], sample_z_[i1]);
    const Eigen::Vector3f p2(sample_x_[i2], sample_y_[i2], sample_z_[i2]);
    Eigen::Vector3f normal = (p1 - p0).cross(p2 - p0);
    const float norm = normal.norm();
    if (!(norm > kMinTriangleArea2)) continue;
    normal /= norm;
    if (normal.dot(options_.up_in_camera) < 0.0f) normal = -normal;
    if (normal.dot(options_.up_in_camera) < cos_max_tilt) continue;
    if (std::abs(normal.x()) > sin_max_roll) continue;
    const float offset = -normal.dot(p0);
    if (offset < options_.min_camera_height_m || offset > options_.max_camera_height_m) continue;
    int score = 0;
    int below = 0;
    for (int i = 0; i < samples; ++i) {
      const float distance = normal.x() * sample_x_[i] + normal.y() * sample_y_[i] +
                             normal.z() * sample_z_[i] + offset;
      score += std::abs(distance) <= band ? 1 : 0;
      below += distance < -options_.below_floor_m ? 1 : 0;
    }
    // The floor is the lowest large plane: one with the scene below it is a table, a seat or,
    // in frames whose background was removed, a person's shoulders or raised forearms.
    if (below > options_.max_below_fraction * samples) continue;
    if (score > best_score) {
      best_score = score;
      best.normal_in_camera = normal;
      best.offset = offset;
      const double w = std::min(1.0, static_cast<double>(score) / candidate_count);
      const double miss_per_draw = 1.0 - w * w * w;
      if (miss_per_draw <= 0.0) break;
      needed_iterations = static_cast<int>(std::ceil(log_miss / std::log(miss_per_draw)));
    }
  }
  // The sample holds 1/stride^2 of the pixels: compare with the full-resolution threshold.
  if (best_score * stride * stride < options_.min_inliers) {
    best.status = FloorStatus::kNoFloor;
    return best;
  }
  best.status = FloorStatus::kFound;
  for (int pass = 0; pass < options_.refine_iterations; ++pass) {
    if (Refine(points, &best) < 3) break;
  }
  // Final count against the final plane.
  int inliers = 0;
  for (int y = 0; y < points.height(); ++y) {
    const Eigen::Vector3f* p_row = points.points().row(y);
    const float* z_row = points.depth_m().row(y);
    for (int x = 0; x < points.width(); ++x) {
      inliers += z_row[x] > 0.0f && std::abs(best.HeightOf(p_row[x])) <= band ? 1 : 0;
    }
  }
  best.inliers = inliers;
  // A floor recedes from the camera: its inliers span a range of depths and of image rows. A
  // plane through a person's forearms (frames whose background was removed) lies at one depth;
  // one along the image's bottom edge, where the frame cuts off the bodies, covers a few rows.
  std::vector<float>& depths = inlier_depths_;
  std::vector<float>& rows = inlier_rows_;
  depths.clear();
  rows.clear();
  for (int y = 0; y < points.height(); y += stride) {
    const Eigen::Vector3f* p_row = points.points().row(y);
    const float* z_row = points.depth_m().row(y);
    for (int x = 0; x < points.width(); x += stride) {
      if (!(z_row[x] > 0.0f) || std::abs(best.HeightOf(p_row[x])) > band) continue;
      depths.push_back(z_row[x]);
      rows.push_back(static_cast<float>(y));
    }
  }
  const auto span = [](std::vector<float>& values) {
    const auto at = [&](double q) {
      const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(values.size() - 1));
      std::nth_element(values.begin(), values.begin() + k, values.end());
      return values[static_cast<std::size_t>(k)];
    };
    return values.size() < 2 ? 0.0f : at(0.9) - at(0.1);
  };
  const bool recedes = span(depths) >= options_.min_depth_span_m &&
                       span(rows) >= options_.min_row_span_fraction * points.height();
  const bool plausible =
      recedes && best.normal_in_camera.dot(options_.up_in_camera) >= cos_max_tilt &&
      std::abs(best.normal_in_camera.x()) <= sin_max_roll &&
      best.offset >= options_.min_camera_height_m && best.offset <= options_.max_camera_height_m;
  if (inliers < options_.min_inliers || !plausible) best.status = FloorStatus::kNoFloor;
  return best;
}

int FloorPlaneFinder::Refine(const OrganizedPoints& points, FloorPlane* plane) const {
  // Weighted moments in double about a reference point (the first inlier) to avoid
  // cancellation. Weights 1 / z^4: the depth noise of structured-light and stereo sensors grows
  // as z^2 (quantization step z^2 / (b f)), so this is inverse-variance weighting; unweighted,
  // the far floor seen at grazing angles tilts the plane by tenths of a degree.
  int count = 0;
  double weight_sum = 0.0;
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_outer = Eigen::Matrix3d::Zero();
  const int stride = options_.refine_stride_px;
  for (int y = 0; y < points.height(); y += stride) {
    const Eigen::Vector3f* p_row = points.points().row(y);
    const float* z_row = points.depth_m().row(y);
    for (int x = 0; x < points.width(); x += stride) {
      if (!(z_row[x] > 0.0f) || std::abs(plane->HeightOf(p_row[x])) > options_.inlier_distance_m) {
        continue;
      }
      if (count == 0) reference = p_row[x].cast<double>();
      const Eigen::Vector3d d = p_row[x].cast<double>() - reference;
      const double z2 = static_cast<double>(z_row[x]) * z_row[x];
      const double weight = 1.0 / (z2 * z2);
      weight_sum += weight;
      sum += weight * d;
      sum_outer += weight * (d * d.transpose());
      ++count;
    }
  }
  if (count < 3) return count;
  const Eigen::Vector3d mean = sum / weight_sum;
  const Eigen::Matrix3d covariance = sum_outer / weight_sum - mean * mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  // Eigenvalues ascend: the first eigenvector is the direction of least spread.
  Eigen::Vector3f normal = solver.eigenvectors().col(0).cast<float>().normalized();
  if (normal.dot(plane->normal_in_camera) < 0.0f) normal = -normal;
  plane->normal_in_camera = normal;
  plane->offset = -normal.dot((reference + mean).cast<float>());
  return count;
}

}  // namespace bodies
