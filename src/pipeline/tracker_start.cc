// The tracker's start without a previous frame (tracker.h: InitialPose, FindPerson): which depth
// region is the person, and a first pose on it.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.h"
#include "core/rotation.h"
#include "pipeline/tracker.h"

namespace bodies {
namespace {

// A person's left-minus-right shoulder vector shorter than this gives no usable facing direction.
constexpr double kMinShoulderSpanM = 0.05;
// The best start of a region is also tried this far to either side (metres): half a body's
// width each way, in steps finer than its limbs.
constexpr double kSideOffsetsM[] = {-0.3, -0.2, -0.1, 0.1, 0.2, 0.3};

// Lowest and highest point of 3V posed vertices along `height` (a floor height, or up . p).
template <typename Height>
std::pair<double, double> VerticalExtent(const Eigen::VectorXd& posed, Height&& height) {
  double lowest = std::numeric_limits<double>::infinity();
  double highest = -lowest;
  for (Eigen::Index i = 0; 3 * i < posed.size(); ++i) {
    const double h = height(posed.segment<3>(3 * i));
    lowest = std::min(lowest, h);
    highest = std::max(highest, h);
  }
  return {lowest, highest};
}

}  // namespace

void PersonSearchOptions::Check() const {
  if (!(min_pixel_fraction > 0 && min_pixel_fraction < 1 && max_extent_m > 0 &&
        max_candidates > 0 && motion_weight >= 0 && min_score >= 0 && on_floor_m >= 0 &&
        tie_score >= 0))
    ThrowInputError("person search options", "sizes, counts and weights must be positive");
  for (const double a : arm_elevations_rad)
    if (!(std::abs(a) <= std::numbers::pi / 2))
      ThrowInputError("person search options", "arm_elevations_rad must be in [-pi/2, pi/2]");
}

Eigen::VectorXd Tracker::UprightPose(Eigen::Vector3d left) const {
  const Eigen::Vector3d up =
      floor_.found() ? floor_.normal_in_camera.cast<double>().eval() : Eigen::Vector3d(0, -1, 0);
  left = (left - left.dot(up) * up).normalized();
  Eigen::Matrix3d camera_from_model_rotation;
  camera_from_model_rotation.col(0) = left;
  camera_from_model_rotation.col(1) = up;
  camera_from_model_rotation.col(2) = left.cross(up);
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(model_.pose_size());
  pose.segment<3>(3) = MatrixToEuler(EulerOrder::kYXZ, camera_from_model_rotation);
  return pose;
}

Eigen::VectorXd Tracker::InitialPose(const Image<std::uint16_t>& depth, double depth_scale,
                                     const PinholeCamera& camera,
                                     const FeatureObservations* features,
                                     const std::string& source) {
  std::optional<Eigen::VectorXd> pose =
      StartPose(depth, depth_scale, camera, features, source, options_.start_on_floor);
  if (!pose) ThrowInputError(source, "no person found to start tracking from");
  return *pose;
}

std::optional<Eigen::VectorXd> Tracker::StartPose(const Image<std::uint16_t>& depth,
                                                  double depth_scale, const PinholeCamera& camera,
                                                  const FeatureObservations* features,
                                                  const std::string& source, bool on_floor) {
  Preprocess(depth, depth_scale, camera, source);
  // The person's left (model +X) in the camera: from the shoulders, or, for a person facing the
  // camera, the camera's +x (their left hand appears on the image's right).
  Eigen::Vector3d left(1, 0, 0);
  const int left_shoulder = model_.FindLandmark("left_shoulder");
  const int right_shoulder = model_.FindLandmark("right_shoulder");
  const int torso = model_.FindLandmark("torso");
  const auto present = [&](int j) {
    return features && j >= 0 && features->positions_in_camera[j].has_value() &&
           features->confidence[j] > 0;
  };
  const Eigen::Vector3d up =
      floor_.found() ? floor_.normal_in_camera.cast<double>().eval() : Eigen::Vector3d(0, -1, 0);
  if (present(left_shoulder) && present(right_shoulder)) {
    const Eigen::Vector3d span = *features->positions_in_camera[left_shoulder] -
                                 *features->positions_in_camera[right_shoulder];
    if ((span - span.dot(up) * up).norm() > kMinShoulderSpanM) left = span;
  }
  Eigen::VectorXd pose = UprightPose(left);
  // Root translation moves every point by the same vector (skinning.h).
  if (present(torso)) {
    skinner_.SetPose(pose);
    skinner_.LandmarkJacobians(landmarks_, nullptr, nullptr);
    pose.head<3>() = *features->positions_in_camera[torso] - landmarks_.segment<3>(3 * torso);
    return pose;
  }
  const PersonStart start = SearchPerson();
  if (!start.found) return std::nullopt;
  if (on_floor) return start.pose;
  pose = start.pose;
  PlaceOnBlob(start.blob, /*use_floor=*/false, pose);
  return pose;
}

Tracker::PersonStart Tracker::FindPerson(const Image<std::uint16_t>& depth, double depth_scale,
                                         const PinholeCamera& camera, const std::string& source) {
  Preprocess(depth, depth_scale, camera, source);
  return SearchPerson();
}

void Tracker::PlaceOnBlob(const PersonBlob& blob, bool use_floor, Eigen::VectorXd& pose) {
  const bool has_floor = floor_.found();
  const Eigen::Vector3d up =
      has_floor ? floor_.normal_in_camera.cast<double>().eval() : Eigen::Vector3d(0, -1, 0);
  const auto height = [&](const Eigen::Vector3d& p) {
    return has_floor ? static_cast<double>(floor_.HeightOf(p.cast<float>())) : up.dot(p);
  };
  skinner_.SetPose(pose);
  skinner_.PoseVertices(posed_);
  Eigen::Vector3d model_centroid = Eigen::Vector3d::Zero();
  for (int i = 0; i < model_.num_vertices(); ++i) model_centroid += posed_.segment<3>(3 * i);
  model_centroid /= model_.num_vertices();
  Eigen::Vector3d centre = blob.centroid_in_camera;
  centre += options_.surface_to_centre_depth_m * centre.normalized();
  Eigen::Vector3d shift = centre - model_centroid;
  if (use_floor) {
    // The vertical from the region's own evidence: the floor under it, or the top the image cut
    // below, or its lowest point.
    const auto [lowest, highest] = VerticalExtent(posed_, height);
    const double moved = up.dot(shift);
    double target = 0;
    bool anchored = true;
    if (has_floor && blob.min_height_m < options_.search.on_floor_m) {
      target = -lowest;  // soles on the floor
    } else if (blob.cut_at_bottom()) {
      target = blob.max_height_m - highest;
    } else if (!has_floor) {
      target = blob.min_height_m - lowest;
    } else {
      anchored = false;
    }
    if (anchored) shift += (target - moved) * up;
  }
  pose.head<3>() += shift;
  for (int i = 0; i < model_.num_vertices(); ++i) posed_.segment<3>(3 * i) += shift;
}

Tracker::PersonStart Tracker::SearchPerson() {
  PersonStart best;
  const FloorPlane* floor = floor_.found() ? &floor_ : nullptr;
  const int width = points_.width();
  const int height = points_.height();
  const int min_pixels = std::max(
      1, static_cast<int>(std::lround(options_.search.min_pixel_fraction * width * height)));
  segmenter_.LabelBlobs(points_, floor, &background_m_, min_pixels, options_.search.max_extent_m,
                        &blobs_);
  const Image<std::int32_t>& labels = segmenter_.labels();
  const Eigen::VectorXd upright = UprightPose(Eigen::Vector3d::UnitX());
  struct Scored {
    std::size_t blob = 0;
    double score = -1, iou = 0;
    Eigen::VectorXd pose;
  };
  std::vector<Scored> scored;
  for (std::size_t b = 0; b < blobs_.size(); ++b) {
    if (static_cast<int>(scored.size()) >= options_.search.max_candidates) break;
    const PersonBlob& blob = blobs_[b];
    if (blob.height_extent() > options_.search.max_extent_m ||
        blob.lateral_extent() > options_.search.max_extent_m || !MayBeLostPerson(blob))
      continue;
    Scored s;
    s.blob = b;
    // Renders posed_ (the body placed) and scores it on the region: the mean of the silhouette
    // IoU and of the share of the render on the region, so that a person joined to the chair
    // beside them is still explained.
    const auto score = [&]() -> double {
      MeshView view;
      view.vertices =
          std::span<const double>(posed_.data(), static_cast<std::size_t>(posed_.size()));
      view.triangles = model_.triangles;
      rasterizer_.Render(camera_, Eigen::Isometry3d::Identity(),
                         std::span<const MeshView>(&view, 1), render_);
      long both = 0, either = 0, rendered_pixels = 0;
      for (int y = 0; y < height; ++y) {
        const std::int32_t* l_row = labels.row(y);
        const std::int32_t* t_row = render_.triangle_id.row(y);
        for (int x = 0; x < width; ++x) {
          const bool in_blob = l_row[x] == blob.label;
          const bool rendered = t_row[x] >= 0;
          both += in_blob && rendered;
          either += in_blob || rendered;
          rendered_pixels += rendered;
        }
      }
      return either > 0 ? 0.5 * static_cast<double>(both) *
                              (1.0 / static_cast<double>(either) +
                               1.0 / static_cast<double>(std::max(rendered_pixels, 1L)))
                        : 0;
    };
    const std::size_t arms = options_.search.arm_elevations_rad.size();
    for (std::size_t a = 0; a <= arms; ++a) {  // a == arms: the rest pose
      Eigen::VectorXd pose = upright;
      if (a < arms) {
        const double elevation = options_.search.arm_elevations_rad[a];
        if (!SetArm(0, {elevation, false}, pose) || !SetArm(1, {elevation, false}, pose)) continue;
      }
      PlaceOnBlob(blob, /*use_floor=*/true, pose);
      const double iou = score();
      if (iou > s.iou) {
        s.iou = iou;
        s.pose = pose;
      }
    }
    // The region's centroid is pulled off the person by what joins them (a chair beside them):
    // the best pose is also tried moved sideways, and kept where it explains the most.
    if (s.pose.size() > 0) {
      const Eigen::Vector3d up =
          floor ? floor_.normal_in_camera.cast<double>().eval() : Eigen::Vector3d(0, -1, 0);
      const Eigen::Vector3d side = (Eigen::Vector3d::UnitX() - up.x() * up).normalized();
      const Eigen::VectorXd centred = s.pose;
      for (const double offset : kSideOffsetsM) {
        Eigen::VectorXd pose = centred;
        pose.head<3>() += offset * side;
        skinner_.SetPose(pose);
        skinner_.PoseVertices(posed_);
        const double iou = score();
        if (iou > s.iou) {
          s.iou = iou;
          s.pose = pose;
        }
      }
    }
    if (s.pose.size() == 0) continue;
    s.score = s.iou * (1 + options_.search.motion_weight * blob.moving_fraction());
    scored.push_back(std::move(s));
  }
  for (const Scored& s : scored) best.regions.push_back({blobs_[s.blob], s.score, s.iou});
  if (scored.empty()) return best;
  double top_score = -1;
  for (const Scored& s : scored) top_score = std::max(top_score, s.score);
  if (top_score < options_.search.min_score) return best;
  // Of the regions that explain about as well as the best, the nearest (a second person behind).
  const Scored* chosen = nullptr;
  for (const Scored& s : scored) {
    if (s.score < top_score - options_.search.tie_score) continue;
    if (!chosen || blobs_[s.blob].median_depth_m < blobs_[chosen->blob].median_depth_m) chosen = &s;
  }
  best.found = true;
  best.blob = blobs_[chosen->blob];
  track_moving_ = best.blob.moving_fraction() > 0.5;
  best.score = chosen->score;
  best.iou = chosen->iou;
  best.pose = chosen->pose;
  summary_.mask_pixels = segmenter_.BlobMask(best.blob, &mask_);
  // Stature: the region's top above the floor, less what the pose's arms add above the crown.
  if (floor && best.blob.min_height_m < options_.search.on_floor_m && best.blob.on_top == 0) {
    const auto height_of = [&](const Eigen::Vector3d& p) {
      return static_cast<double>(floor_.HeightOf(p.cast<float>()));
    };
    skinner_.SetPose(best.pose);
    skinner_.PoseVertices(posed_);
    const auto [pose_low, pose_high] = VerticalExtent(posed_, height_of);
    Eigen::VectorXd rest = best.pose;
    rest.tail(rest.size() - 6).setZero();
    skinner_.SetPose(rest);
    skinner_.PoseVertices(posed_);
    const auto [rest_low, rest_high] = VerticalExtent(posed_, height_of);
    if (pose_high - pose_low > 0)
      best.stature_m = best.blob.max_height_m * (rest_high - rest_low) / (pose_high - pose_low);
  }
  return best;
}

}  // namespace bodies
