#include "pipeline/tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/rotation.h"
#include "sim/motion.h"

namespace bodies {
namespace {

using Clock = std::chrono::steady_clock;

// Side (pixels) of the cells of the contour-pixel grid (Tracker::BuildContourGrid).
constexpr int kContourCell = 8;
// Tracker::GrazingBand counts at most this many pixels.
constexpr int kMaxGrazingBand = 4;

// into |= from, pixel by pixel (two masks of one size).
void UniteMask(const Image<std::uint8_t>& from, Image<std::uint8_t>& into) {
  BODIES_CHECK(from.size() == into.size(), "masks of different sizes");
  const std::uint8_t* in = from.data();
  std::uint8_t* out = into.data();
  for (std::size_t i = 0; i < into.size(); ++i) out[i] |= in[i];
}

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

void TrackerOptions::Check() const {
  problem.Check();
  feature_schedule.Check();
  normals.Check();
  segmentation.Check();
  search.Check();
  contour.Check();
  silhouette.Check();
  floor.Check();
  const auto require = [](bool ok, const char* what) {
    if (!ok) ThrowInputError("TrackerOptions", what);
  };
  require(outer_iterations >= 0, "outer_iterations must be >= 0");
  require(ik_iterations > 0 && inner_iterations > 0, "iteration counts must be > 0");
  require(max_surface_distance_m > 0, "max_surface_distance_m must be > 0");
  require(max_normal_angle_rad > 0 && max_normal_angle_rad <= M_PI,
          "max_normal_angle_rad must be in (0, pi]");
  require(visibility_tolerance_m > 0, "visibility_tolerance_m must be > 0");
  require(surface_vertex_stride > 0 && seed_vertex_stride > 0, "strides must be > 0");
  require(max_contour_distance_px > 0, "max_contour_distance_px must be > 0");
  require(std::isfinite(outline_edge_bleed_px) && std::abs(outline_edge_bleed_px) <= 5,
          "outline_edge_bleed_px must be in [-5, 5]");
  require(std::isfinite(outline_arm_extra_bleed_px) && std::abs(outline_arm_extra_bleed_px) <= 5,
          "outline_arm_extra_bleed_px must be in [-5, 5]");
  require(outline_edge_grazing_rad > 0 && outline_edge_grazing_rad <= M_PI / 2,
          "outline_edge_grazing_rad must be in (0, pi/2]");
  require(outline_closing_px >= 0 && outline_closing_px <= 10,
          "outline_closing_px must be in [0, 10]");
  require(max_contour_normal_angle_rad > 0 && max_contour_normal_angle_rad <= M_PI,
          "max_contour_normal_angle_rad must be in (0, pi]");
  require(max_feature_jump_m >= 0, "max_feature_jump_m must be >= 0");
  require(min_overlap >= 0 && min_overlap <= 1, "min_overlap must be in [0, 1]");
  require(surface_to_centre_depth_m >= 0, "surface_to_centre_depth_m must be >= 0");
  require(prediction_gain >= 0 && prediction_gain <= 1, "prediction_gain must be in [0, 1]");
  require(hidden_arm_max_matches >= 0, "hidden_arm_max_matches must be >= 0");
  require(lost_after_frames >= 0 && reacquire_near_frames >= 0 && reacquire_radius_m > 0,
          "lost_after_frames and reacquire_near_frames must be >= 0, reacquire_radius_m > 0");
  require(std::isfinite(hidden_arm_smoothness_scale) && hidden_arm_smoothness_scale >= 1,
          "hidden_arm_smoothness_scale must be >= 1");
  require(std::isfinite(hidden_arm_feature_weight) && hidden_arm_feature_weight >= 0,
          "hidden_arm_feature_weight must be finite and >= 0");
  require(max_discrepancy_m > 0, "max_discrepancy_m must be > 0");
  require(failure_discrepancy_ratio >= 1, "failure_discrepancy_ratio must be >= 1");
  require(discrepancy_window >= 1, "discrepancy_window must be >= 1");
  require(recovery_yaw_penalty_m >= 0 && recovery_motion_penalty >= 0,
          "recovery_yaw_penalty_m and recovery_motion_penalty must be >= 0");
  require(max_unrecovered_frames >= 0 && arm_check_interval >= 0,
          "max_unrecovered_frames and arm_check_interval must be >= 0");
  require(recovery_arm_motion_penalty >= 0, "recovery_arm_motion_penalty must be >= 0");
  require(recovery_arm_min_explained_gain >= 0 && recovery_arm_min_explained_gain <= 1,
          "recovery_arm_min_explained_gain must be in [0, 1]");
  require(recovery_arm_screen_tolerance_m > 0, "recovery_arm_screen_tolerance_m must be > 0");
  for (const double a : recovery_arm_elevations_rad)
    require(std::isfinite(a) && std::abs(a) <= M_PI / 2,
            "recovery_arm_elevations_rad must be in [-pi/2, pi/2]");
  for (const double a : recovery_arm_forward_rad)
    require(std::isfinite(a) && std::abs(a) <= M_PI,
            "recovery_arm_forward_rad must be in [-pi, pi]");
  require(
      failure_uncovered_ratio >= 1 && min_uncovered_fraction >= 0 && min_uncovered_fraction <= 1,
      "failure_uncovered_ratio must be >= 1, min_uncovered_fraction in [0, 1]");
  require(free_space_min_px >= 0 && free_space_weight >= 0,
          "free_space_min_px and free_space_weight must be >= 0");
  require(contour_robust_scale_px > 0 && surface_robust_scale_m > 0, "robust scales must be > 0");
  require(discrepancy_truncation_m > 0, "discrepancy_truncation_m must be > 0");
  require(border_margin_px >= 0, "border_margin_px must be >= 0");
  require(floor_contour_margin_m >= 0, "floor_contour_margin_m must be >= 0");
  for (const double yaw : recovery_yaw_offsets_rad)
    require(std::isfinite(yaw), "recovery_yaw_offsets_rad must be finite");
}

Tracker::Tracker(const BodyModel& model, const Eigen::VectorXd& shape,
                 const TrackerOptions& options, const PosePrior* prior)
    : model_(model),
      options_(options),
      skinner_(model),
      problem_(skinner_, options.problem, prior),
      floor_finder_(options.floor),
      segmenter_(options.segmentation),
      normal_estimator_(options.normals),
      contour_extractor_(options.contour),
      silhouette_extractor_(options.silhouette) {
  options_.Check();
  skinner_.SetShape(shape);
  ik_solver_ = options_.problem.solver;
  ik_solver_.max_iterations = options_.ik_iterations;
  inner_solver_ = options_.problem.solver;
  inner_solver_.max_iterations = options_.inner_iterations;
  vertex_normals_.resize(static_cast<std::size_t>(model_.num_vertices()));
  const int size = 2 * options_.outline_closing_px + 1;
  closing_kernel_.Resize(size, size);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(size, size));
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) closing_kernel_(x, y) = kernel.at<std::uint8_t>(y, x);
  // left_X <-> right_X (DESIGN.md's tracker joint names).
  const std::string left = "left_";
  const std::string right = "right_";
  mirror_.assign(model_.landmarks.size(), -1);
  for (std::size_t j = 0; j < model_.landmarks.size(); ++j) {
    const std::string& name = model_.landmarks[j].name;
    if (name.rfind(left, 0) == 0) {
      mirror_[j] = model_.FindLandmark(right + name.substr(left.size()));
    } else if (name.rfind(right, 0) == 0) {
      mirror_[j] = model_.FindLandmark(left + name.substr(right.size()));
    }
  }
  // The bones the shoulder and elbow joints ride on: the upper arm and the forearm.
  const char* sides[2] = {"left_", "right_"};
  for (int side = 0; side < 2; ++side) {
    const int shoulder = model_.FindLandmark(std::string(sides[side]) + "shoulder");
    const int elbow = model_.FindLandmark(std::string(sides[side]) + "elbow");
    if (shoulder >= 0)
      arm_bones_[side][0] = model_.landmarks[static_cast<std::size_t>(shoulder)].bone;
    if (elbow >= 0) arm_bones_[side][1] = model_.landmarks[static_cast<std::size_t>(elbow)].bone;
  }
  // The bones between each upper arm and the spine (a clavicle, a shoulder): the ancestors of
  // one upper arm that are not ancestors of the other.
  const std::vector<int>& parent = model_.skeleton.parent;
  const auto is_ancestor = [&](int bone, int of) {
    for (int b = of; b >= 0; b = parent[static_cast<std::size_t>(b)])
      if (b == bone) return true;
    return false;
  };
  for (int side = 0; side < 2; ++side) {
    const int upper = arm_bones_[side][0];
    const int other = arm_bones_[1 - side][0];
    if (upper < 0 || other < 0) continue;
    for (int b = parent[static_cast<std::size_t>(upper)]; b >= 0 && !is_ancestor(b, other);
         b = parent[static_cast<std::size_t>(b)])
      arm_roots_[side].push_back(b);
  }
  // Each arm's chain (its roots, the upper arm and every bone below it) with the mirror bone of
  // each, found by the side suffix of the name; an arm without a full mirror is not mirrored.
  const auto mirror_name = [](const std::string& name) {
    static const char* const kPairs[][2] = {{"_l", "_r"}, {".L", ".R"}, {"_L", "_R"}, {".l", ".r"}};
    for (const auto& pair : kPairs) {
      for (int k = 0; k < 2; ++k) {
        const std::string from = pair[k], to = pair[1 - k];
        if (name.size() > from.size() &&
            name.compare(name.size() - from.size(), from.size(), from) == 0)
          return name.substr(0, name.size() - from.size()) + to;
      }
    }
    return std::string();
  };
  vertex_arm_side_.assign(static_cast<std::size_t>(model_.num_vertices()), -1);
  std::vector<int> bone_side(static_cast<std::size_t>(model_.skeleton.size()), -1);
  for (int side = 0; side < 2; ++side) {
    const int upper = arm_bones_[side][0];
    if (upper < 0) continue;
    std::vector<int> chain = arm_roots_[side];
    for (int b = 0; b < model_.skeleton.size(); ++b)
      if (is_ancestor(upper, b)) chain.push_back(b);
    bool complete = true;
    for (const int b : chain) {
      bone_side[static_cast<std::size_t>(b)] = side;
      const int m = model_.skeleton.Find(
          mirror_name(model_.skeleton.bone_names[static_cast<std::size_t>(b)]));
      if (m < 0) complete = false;
      arm_mirror_[side].push_back({b, m});
    }
    if (!complete) arm_mirror_[side].clear();
  }
  landmark_arm_side_.assign(model_.landmarks.size(), -1);
  for (std::size_t j = 0; j < model_.landmarks.size(); ++j) {
    const int bone = model_.landmarks[j].bone;
    if (bone >= 0) landmark_arm_side_[j] = bone_side[static_cast<std::size_t>(bone)];
  }
  const std::vector<BodyPart> parts = BodyPartOfVertices(model_);
  vertex_edge_bleed_px_.assign(parts.size(), options_.outline_edge_bleed_px);
  for (std::size_t v = 0; v < parts.size(); ++v)
    if (parts[v] == BodyPart::kLeftArm || parts[v] == BodyPart::kRightArm)
      vertex_edge_bleed_px_[v] += options_.outline_arm_extra_bleed_px;
  const std::vector<int> dominant = DominantBoneOfVertices(model_);
  vertex_bone_ = dominant;
  bone_vertices_.assign(static_cast<std::size_t>(model_.skeleton.size()), 0);
  for (const int bone : dominant)
    if (bone >= 0) ++bone_vertices_[static_cast<std::size_t>(bone)];
  for (std::size_t v = 0; v < dominant.size(); ++v) {
    if (dominant[v] >= 0) vertex_arm_side_[v] = bone_side[static_cast<std::size_t>(dominant[v])];
  }
}

void Tracker::Preprocess(const Image<std::uint16_t>& depth, double depth_scale,
                         const PinholeCamera& camera, const std::string& source) {
  camera_ = camera;
  points_.Compute(depth, depth_scale, camera, source);
  // The camera does not move during a sequence: the floor of the first frame holds for all.
  if (!floor_fitted_) {
    floor_ = floor_finder_.Find(points_);
    floor_fitted_ = true;
  }
}

void Tracker::GateFeatures(const FeatureObservations* features, bool gate) {
  // Expects the skinner posed at the previous pose.
  const std::size_t count = model_.landmarks.size();
  gated_features_.positions_in_camera.assign(count, std::nullopt);
  gated_features_.confidence.assign(count, 0.0);
  if (!features) return;
  BODIES_CHECK(
      features->positions_in_camera.size() == count && features->confidence.size() == count,
      "features not in model.landmarks order");
  skinner_.LandmarkJacobians(landmarks_, nullptr, nullptr);
  const auto predicted = [&](std::size_t j) {
    return Eigen::Vector3d(landmarks_.segment<3>(3 * static_cast<int>(j)));
  };
  // A skeleton tracker confuses left and right when the person faces away (NiTE does; so does
  // the simulated one): when the previous pose explains the mirrored labels better, swap them.
  bool swap = false;
  if (gate) {
    double direct = 0;
    double mirrored = 0;
    for (std::size_t j = 0; j < count; ++j) {
      const int partner = mirror_[j];
      if (partner < 0) continue;  // before indexing: [-1] is UB even unread (UBSan)
      const auto& own = features->positions_in_camera[j];
      const auto& other = features->positions_in_camera[static_cast<std::size_t>(partner)];
      if (!own || !other) continue;
      direct += (*own - predicted(j)).norm();
      mirrored += (*other - predicted(j)).norm();
    }
    swap = mirrored < direct;
  }
  summary_.swapped_landmarks = swap;
  for (std::size_t j = 0; j < count; ++j) {
    const std::size_t source = swap && mirror_[j] >= 0 ? static_cast<std::size_t>(mirror_[j]) : j;
    const auto& position = features->positions_in_camera[source];
    if (!position) continue;
    const double jump = (*position - predicted(j)).norm();
    if (gate && options_.max_feature_jump_m > 0 && jump > options_.max_feature_jump_m) continue;
    gated_features_.positions_in_camera[j] = position;
    gated_features_.confidence[j] = features->confidence[source];
  }
}

void Tracker::RenderPose(const Eigen::VectorXd& pose) {
  skinner_.SetPose(pose);
  skinner_.PoseVertices(posed_);
  MeshView view;
  view.vertices = std::span<const double>(posed_.data(), static_cast<std::size_t>(posed_.size()));
  view.triangles = model_.triangles;
  rasterizer_.Render(camera_, Eigen::Isometry3d::Identity(), std::span<const MeshView>(&view, 1),
                     render_);
}

void Tracker::ComputeVertexNormals() {
  // Area-weighted: the cross product of two edges is twice the triangle's area times its normal.
  std::fill(vertex_normals_.begin(), vertex_normals_.end(), Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& t : model_.triangles) {
    const Eigen::Vector3d a = posed_.segment<3>(3 * t[0]);
    const Eigen::Vector3d b = posed_.segment<3>(3 * t[1]);
    const Eigen::Vector3d c = posed_.segment<3>(3 * t[2]);
    const Eigen::Vector3d n = (b - a).cross(c - a);
    vertex_normals_[t[0]] += n;
    vertex_normals_[t[1]] += n;
    vertex_normals_[t[2]] += n;
  }
  for (Eigen::Vector3d& n : vertex_normals_) {
    const double norm = n.norm();
    if (norm > 0) n /= norm;
  }
}

void Tracker::FindSurfaceCorrespondences() {
  // Eq. (2), projective association (§2.3): each visible template vertex facing the camera is
  // paired with the depth point at its pixel.
  candidate_vertices_.clear();
  candidate_pixels_.clear();
  const Image<float>& depth_m = points_.depth_m();
  for (int i = 0; i < model_.num_vertices(); i += options_.surface_vertex_stride) {
    const Eigen::Vector3d v = posed_.segment<3>(3 * i);
    if (v.z() <= rasterizer_.options().near_m) continue;
    if (vertex_normals_[i].dot(v) >= 0) continue;  // faces away from the camera
    const Eigen::Vector2d uv = camera_.Project(v);
    const int x = static_cast<int>(std::lround(uv.x()));
    const int y = static_cast<int>(std::lround(uv.y()));
    if (!depth_m.InBounds(x, y) || mask_(x, y) == 0 || depth_m(x, y) <= 0) continue;
    const float rendered = render_.depth_m(x, y);
    if (rendered <= 0 || std::abs(rendered - v.z()) > options_.visibility_tolerance_m) continue;
    candidate_vertices_.push_back(i);
    candidate_pixels_.emplace_back(x, y);
  }
  // Normals only where they are used: a few thousand pixels, not the whole frame.
  normal_estimator_.ComputeAt(points_, candidate_pixels_, &candidate_normals_);
  surface_matches_.clear();
  const double min_cos = std::cos(options_.max_normal_angle_rad);
  for (std::size_t k = 0; k < candidate_vertices_.size(); ++k) {
    const Eigen::Vector3f& normal = candidate_normals_[k];
    if (normal.squaredNorm() == 0) continue;
    const int i = candidate_vertices_[k];
    const Eigen::Vector3d point =
        points_.points()(candidate_pixels_[k].x(), candidate_pixels_[k].y()).cast<double>();
    const Eigen::Vector3d normal_d = normal.cast<double>();
    if ((point - posed_.segment<3>(3 * i)).norm() > options_.max_surface_distance_m) continue;
    if (normal_d.dot(vertex_normals_[i]) < min_cos) continue;
    const double distance =
        normal_d.dot(posed_.segment<3>(3 * i) - point) / options_.surface_robust_scale_m;
    surface_matches_.push_back({i, point, normal_d, 1.0 / (1.0 + distance * distance)});
  }
}

void Tracker::ComputeFreeSpace() {
  const int width = mask_.width();
  const int height = mask_.height();
  outside_.Resize(width, height);
  outside_distance_.Resize(width, height);
  nearest_label_.Resize(width, height);
  mask_pixels_.clear();
  // OpenCV labels the zero pixels of its input (here: the mask) 1, 2, ... in row-major order.
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const bool person = mask_(x, y) != 0;
      outside_(x, y) = person ? 0 : 255;
      if (person) mask_pixels_.emplace_back(x, y);
    }
  }
  if (mask_pixels_.empty()) return;
  cv::Mat outside(height, width, CV_8UC1, outside_.data());
  cv::Mat distance(height, width, CV_32FC1, outside_distance_.data());
  cv::Mat labels(height, width, CV_32SC1, nearest_label_.data());
  cv::distanceTransform(outside, distance, labels, cv::DIST_L2, cv::DIST_MASK_5,
                        cv::DIST_LABEL_PIXEL);
  BODIES_CHECK(distance.data == reinterpret_cast<uchar*>(outside_distance_.data()) &&
                   labels.data == reinterpret_cast<uchar*>(nearest_label_.data()),
               "distanceTransform reallocated its output");
}

void Tracker::BuildContourGrid(std::span<const ContourPixel> contour) {
  // Counting sort of the contour pixels by cell: the nearest-pixel search of every silhouette
  // vertex then visits a few cells instead of the whole contour (brute force cost ~30 ms of the
  // ~100 ms per 640x480 frame on MakeHuman, bench/track_table2's "no contour" row).
  grid_width_ = (mask_.width() + kContourCell - 1) / kContourCell;
  grid_height_ = (mask_.height() + kContourCell - 1) / kContourCell;
  grid_start_.assign(static_cast<std::size_t>(grid_width_ * grid_height_ + 1), 0);
  const auto cell_of = [&](const ContourPixel& p) {
    return (p.pixel.y() / kContourCell) * grid_width_ + p.pixel.x() / kContourCell;
  };
  for (const ContourPixel& p : contour) ++grid_start_[static_cast<std::size_t>(cell_of(p) + 1)];
  for (std::size_t c = 1; c < grid_start_.size(); ++c) grid_start_[c] += grid_start_[c - 1];
  grid_items_.resize(contour.size());
  grid_fill_.assign(grid_start_.begin(), grid_start_.end() - 1);
  for (std::size_t c = 0; c < contour.size(); ++c)
    grid_items_[static_cast<std::size_t>(
        grid_fill_[static_cast<std::size_t>(cell_of(contour[c]))]++)] = static_cast<int>(c);
}

void Tracker::FindContourCorrespondences() {
  // §2.4: each silhouette vertex of the render is paired with the nearest depth-contour pixel
  // whose 2D normal points the same way (an arm's left edge never matches its right edge).
  silhouette_extractor_.Extract(render_.triangle_id, render_.barycentric, model_.triangles,
                                &silhouette_);
  MatchSilhouette(depth_contour_, &contour_matches_, /*outline=*/false);
}

int Tracker::GrazingBand(const SilhouetteVertex& s) const {
  // From the silhouette vertex's boundary pixel inwards, the pixels whose triangle the camera
  // sees at more than outline_edge_grazing_rad from its normal (face normal of the posed mesh).
  const double cos_max = std::cos(options_.outline_edge_grazing_rad);
  int band = 0;
  for (; band < kMaxGrazingBand; ++band) {
    const int x = static_cast<int>(std::lround(s.pixel.x() - band * s.normal.x()));
    const int y = static_cast<int>(std::lround(s.pixel.y() - band * s.normal.y()));
    if (!render_.triangle_id.InBounds(x, y) || render_.triangle_id(x, y) < 0) break;
    const Eigen::Vector3i& t =
        model_.triangles[static_cast<std::size_t>(render_.triangle_id(x, y))];
    const Eigen::Vector3d a = posed_.segment<3>(3 * t[0]);
    const Eigen::Vector3d normal =
        (posed_.segment<3>(3 * t[1]) - a).cross(posed_.segment<3>(3 * t[2]) - a);
    const Eigen::Vector3d ray = camera_.Unproject(x, y, 1.0);
    const double denominator = normal.norm() * ray.norm();
    if (!(denominator > 0) || std::abs(normal.dot(ray)) >= cos_max * denominator) break;
  }
  return band;
}

void Tracker::MatchSilhouette(std::span<const ContourPixel> contour,
                              std::vector<ContourCorrespondence>* matches, bool outline) const {
  matches->clear();
  const bool predict_sensor_edge = outline && options_.outline_edge_bleed_px != 0;
  const double min_cos = std::cos(options_.max_contour_normal_angle_rad);
  const double max_distance2 = options_.max_contour_distance_px * options_.max_contour_distance_px;
  const float reach = static_cast<float>(options_.max_contour_distance_px);
  const float margin = static_cast<float>(options_.border_margin_px);
  const float right = static_cast<float>(render_.triangle_id.width() - 1) - margin;
  const float bottom = static_cast<float>(render_.triangle_id.height() - 1) - margin;
  const bool near_floor_check = floor_.found() && options_.floor_contour_margin_m > 0;
  for (const SilhouetteVertex& s : silhouette_) {
    if (s.pixel.x() < margin || s.pixel.y() < margin || s.pixel.x() > right || s.pixel.y() > bottom)
      continue;
    if (near_floor_check && floor_.HeightOf(posed_.segment<3>(3 * s.vertex).cast<float>()) <
                                options_.floor_contour_margin_m)
      continue;
    const int px = static_cast<int>(std::lround(s.pixel.x()));
    const int py = static_cast<int>(std::lround(s.pixel.y()));
    if (!mask_pixels_.empty() && mask_.InBounds(px, py) && mask_(px, py) == 0 &&
        outside_distance_(px, py) > options_.free_space_min_px) {
      const int label = nearest_label_(px, py);
      if (label >= 1 && label <= static_cast<int>(mask_pixels_.size())) {
        const Eigen::Vector2d target =
            mask_pixels_[static_cast<std::size_t>(label - 1)].cast<double>();
        const Eigen::Vector2d away = s.pixel.cast<double>() - target;
        if (away.norm() > 0) {
          matches->push_back({s.vertex, target, away.normalized(), options_.free_space_weight});
          continue;
        }
      }
    }
    double best = max_distance2;
    int best_index = -1;
    // Only the grid cells within max_contour_distance_px (ContourGrid).
    const int x0 = std::max(0, static_cast<int>((s.pixel.x() - reach) / kContourCell));
    const int x1 =
        std::min(grid_width_ - 1, static_cast<int>((s.pixel.x() + reach) / kContourCell));
    const int y0 = std::max(0, static_cast<int>((s.pixel.y() - reach) / kContourCell));
    const int y1 =
        std::min(grid_height_ - 1, static_cast<int>((s.pixel.y() + reach) / kContourCell));
    for (int gy = y0; gy <= y1; ++gy) {
      for (int gx = x0; gx <= x1; ++gx) {
        const int cell = gy * grid_width_ + gx;
        for (int k = grid_start_[cell]; k < grid_start_[cell + 1]; ++k) {
          const int c = grid_items_[k];
          const ContourPixel& p = contour[static_cast<std::size_t>(c)];
          if (p.normal.dot(s.normal) < min_cos) continue;
          const double d2 = (p.pixel.cast<float>() - s.pixel).squaredNorm();
          if (d2 < best || (d2 == best && c < best_index)) {
            best = d2;
            best_index = c;
          }
        }
      }
    }
    if (best_index < 0) continue;
    const ContourPixel& p = contour[static_cast<std::size_t>(best_index)];
    const Eigen::Vector2d normal = p.normal.cast<double>().normalized();
    const double distance = normal.dot(s.pixel.cast<double>() - p.pixel.cast<double>()) /
                            options_.contour_robust_scale_px;
    // The vertex stands for the render's boundary pixels that show it, which lie where the
    // depth contour's pixels lie on the data (the outermost pixels inside the outline); the
    // vertex itself is up to half a triangle inside. An outline match's target moves by that
    // offset, so that the residual compares boundary pixels with boundary pixels and the vertex
    // only carries the Jacobian; the tracker's own matches pair the vertex itself (Eq. 3).
    Eigen::Vector2d target = p.pixel.cast<double>();
    if (outline) {
      const Eigen::Vector3d v = posed_.segment<3>(3 * s.vertex);
      if (v.z() > 0) target -= s.pixel.cast<double>() - camera_.Project(v);
    }
    // The sensor's outline lies outline_edge_bleed_px outside the body's, one pixel less for
    // each pixel of grazing band inside it (TrackerOptions): the model's outline is expected
    // there.
    if (predict_sensor_edge)
      target -=
          (vertex_edge_bleed_px_[static_cast<std::size_t>(s.vertex)] - GrazingBand(s)) * normal;
    matches->push_back({s.vertex, target, normal, 1.0 / (1.0 + distance * distance)});
  }
}

void Tracker::OutlineMatches(std::vector<ContourCorrespondence>* matches) {
  matches->clear();
  if (depth_contour_.empty()) return;
  // The silhouette at the pose TrackNext returns, whose render TrackFrame and KeepAttempt leave
  // in render_ (the matches of the last outer iteration were made one solve earlier).
  silhouette_extractor_.Extract(render_.triangle_id, render_.barycentric, model_.triangles,
                                &silhouette_);
  // The outline is where the person meets what is not the person. Grazing surfaces return no
  // depth, so inside the person's outline lie gaps of missing data, and the contour pixels
  // beside them would count as outline; closing the mask's gaps of missing data first (up to
  // about twice outline_closing_px wide) leaves only the outer layer of the contour.
  const int width = mask_.width();
  const int height = mask_.height();
  closed_mask_.Resize(width, height);
  const cv::Mat mask(height, width, CV_8UC1, mask_.data());
  cv::Mat closed(height, width, CV_8UC1, closed_mask_.data());
  const cv::Mat kernel(closing_kernel_.height(), closing_kernel_.width(), CV_8UC1,
                       closing_kernel_.data());
  cv::morphologyEx(mask, closed, cv::MORPH_CLOSE, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
                   cv::Scalar(0));
  BODIES_CHECK(closed.data == closed_mask_.data(), "morphologyEx reallocated its output");
  // Only gaps WITHOUT data are filled: a gap that shows the background (between an arm and the
  // torso) is outline.
  const Image<float>& observed = points_.depth_m();
  for (int y = 0; y < height; ++y) {
    const float* depth = observed.row(y);
    const std::uint8_t* person = mask_.row(y);
    std::uint8_t* out = closed_mask_.row(y);
    for (int x = 0; x < width; ++x)
      if (person[x] == 0 && depth[x] > 0) out[x] = 0;
  }
  outline_contour_.clear();
  for (const ContourPixel& p : depth_contour_)
    if (OnMaskOutline(closed_mask_, p.pixel.x(), p.pixel.y())) outline_contour_.push_back(p);
  BuildContourGrid(outline_contour_);
  // Boundary pixels are compared with boundary pixels (MatchSilhouette), unlike the tracker's
  // own matches: the predicted edge is an offset from the body's outline.
  MatchSilhouette(outline_contour_, matches, /*outline=*/true);
  BuildContourGrid(depth_contour_);  // the grid of the frame's whole contour, as before
}

double Tracker::Overlap() {
  int rendered = 0;
  int on_mask = 0;
  int person = 0;
  for (int y = 0; y < render_.triangle_id.height(); ++y) {
    const std::int32_t* ids = render_.triangle_id.row(y);
    const std::uint8_t* mask = mask_.row(y);
    for (int x = 0; x < render_.triangle_id.width(); ++x) {
      if (mask[x] != 0) ++person;
      if (ids[x] < 0) continue;
      ++rendered;
      if (mask[x] != 0) ++on_mask;
    }
  }
  summary_.coverage = person > 0 ? static_cast<double>(on_mask) / person : 0.0;
  return rendered > 0 ? static_cast<double>(on_mask) / rendered : 0.0;
}

double Tracker::DepthDiscrepancy(double* explained, double explained_tolerance_m) const {
  // Symmetric: a model off the person (render without mask) and a person the model misses (mask
  // without render) both cost the truncation, so the score does not reward a shrinking overlap.
  const float truncation = static_cast<float>(options_.discrepancy_truncation_m);
  const Image<float>& observed = points_.depth_m();
  const float tolerance =
      explained_tolerance_m > 0 ? static_cast<float>(explained_tolerance_m) : 0.5f * truncation;
  double sum = 0;
  int count = 0;
  int person_count = 0;
  int explained_count = 0;
  for (int y = 0; y < observed.height(); ++y) {
    const std::int32_t* ids = render_.triangle_id.row(y);
    const float* rendered = render_.depth_m.row(y);
    const float* depth = observed.row(y);
    const std::uint8_t* mask = mask_.row(y);
    for (int x = 0; x < observed.width(); ++x) {
      const bool model = ids[x] >= 0;
      const bool person = mask[x] != 0;
      if (!model && !person) continue;
      ++count;
      person_count += person ? 1 : 0;
      if (model && person && depth[x] > 0) {
        const float error = std::abs(rendered[x] - depth[x]);
        sum += std::min(error, truncation);
        explained_count += error < tolerance ? 1 : 0;
      } else {
        sum += truncation;
      }
    }
  }
  if (explained)
    *explained = person_count > 0 ? static_cast<double>(explained_count) / person_count : 0.0;
  return count > 0 ? sum / count : options_.discrepancy_truncation_m;
}

double Tracker::RecentMedian(const std::vector<double>& ring) {
  const int count = std::min(discrepancy_count_, options_.discrepancy_window);
  if (count == 0) return 0;
  sorted_discrepancies_.assign(ring.begin(), ring.begin() + count);
  std::nth_element(sorted_discrepancies_.begin(), sorted_discrepancies_.begin() + count / 2,
                   sorted_discrepancies_.end());
  return sorted_discrepancies_[static_cast<std::size_t>(count / 2)];
}

std::string Tracker::FailureReason() const {
  if (summary_.overlap < options_.min_overlap) return "overlap below min_overlap";
  // Judged against what the recent frames' poses explained with this shape, so that a subject
  // far from the current shape (loose clothes, a heavy body) is not a failure in every frame;
  // the absolute limit holds only until a frame has set that baseline, and not on the first
  // frame (it sets it, and has no previous pose to recover from).
  if (recent_median_ > 0) {
    if (summary_.discrepancy_m > options_.failure_discrepancy_ratio * recent_median_)
      return "depth discrepancy jumped above the recent frames'";
  } else if (history_ > 0 && summary_.discrepancy_m > options_.max_discrepancy_m) {
    return "depth discrepancy above max_discrepancy_m";
  }
  if (recent_uncovered_ > 0 && 1 - summary_.coverage > options_.min_uncovered_fraction &&
      1 - summary_.coverage > options_.failure_uncovered_ratio * recent_uncovered_)
    return "person pixels the model misses jumped above the recent frames'";
  return "";
}

Eigen::VectorXd Tracker::TurnedPose(const Eigen::VectorXd& pose, const Eigen::Vector3d& up,
                                    double yaw_rad) {
  const int torso = std::max(model_.FindLandmark("torso"), 0);
  skinner_.SetPose(pose);
  skinner_.LandmarkJacobians(landmarks_, nullptr, nullptr);
  const Eigen::Vector3d centre = landmarks_.segment<3>(3 * torso);
  Eigen::VectorXd turned = pose;
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(yaw_rad, up).toRotationMatrix() *
                                   EulerToMatrix(EulerOrder::kYXZ, pose.segment<3>(3));
  turned.segment<3>(3) = MatrixToEuler(EulerOrder::kYXZ, rotation);
  skinner_.SetPose(turned);
  skinner_.LandmarkJacobians(landmarks_, nullptr, nullptr);
  // Root translation moves every point by the same vector: put the torso back where it was.
  turned.head<3>() += centre - landmarks_.segment<3>(3 * torso);
  return turned;
}

bool Tracker::SetArm(int side, const ArmStart& arm, Eigen::VectorXd& pose) const {
  const int upper = arm_bones_[side][0];
  const int fore = arm_bones_[side][1];
  const int upper_column = upper >= 0 ? PoseColumn(model_, upper) : -1;
  if (upper_column < 0) return false;
  // The model's +X is the person's left, +Z forward (sim/motion.h).
  const double lateral = side == 0 ? 1.0 : -1.0;
  const Eigen::Vector3d rest = RestBoneDirection(model_, upper);
  const double rest_elevation = std::atan2(rest.y(), std::abs(rest.x()));
  const Eigen::Matrix3d relative =
      arm.forward
          ? SwingToward(rest, Eigen::Vector3d::UnitZ(), arm.angle_rad)
          : Eigen::AngleAxisd(lateral * (arm.angle_rad - rest_elevation), Eigen::Vector3d::UnitZ())
                .toRotationMatrix();
  pose.segment<3>(upper_column) = EulerForRelativeRotation(model_, upper, relative);
  const int fore_column = fore >= 0 ? PoseColumn(model_, fore) : -1;
  if (fore_column >= 0) pose.segment<3>(fore_column).setZero();
  for (const int bone : arm_roots_[side]) {
    const int column = PoseColumn(model_, bone);
    if (column >= 0) pose.segment<3>(column).setZero();
  }
  return true;
}

void Tracker::ArmHypotheses(const Eigen::VectorXd& pose, int side) {
  num_arm_starts_ = 0;
  // Sized once: the starts are overwritten in place, no allocation per frame.
  arm_starts_.resize(options_.recovery_arm_elevations_rad.size() +
                     options_.recovery_arm_forward_rad.size());
  const auto add = [&](const ArmStart& arm) {
    Eigen::VectorXd& start = arm_starts_[num_arm_starts_];
    start = pose;
    if (SetArm(side, arm, start)) ++num_arm_starts_;
  };
  for (const double elevation : options_.recovery_arm_elevations_rad) add({elevation, false});
  for (const double swing : options_.recovery_arm_forward_rad) add({swing, true});
}

bool Tracker::ArmHeldByFeatures(int side) const {
  int present = 0;
  for (std::size_t j = 0; j < gated_features_.confidence.size(); ++j)
    if (landmark_arm_side_[j] == side && gated_features_.positions_in_camera[j] &&
        gated_features_.confidence[j] > 0)
      ++present;
  return present >= 2;
}

int Tracker::MirrorHiddenArm(Eigen::VectorXd& pose) const {
  for (int side = 0; side < 2; ++side) {
    if (arm_unseen_frames_[side] > arm_unseen_frames_[1 - side] && !ArmHeldByFeatures(side)) {
      MirrorArm(1 - side, pose);
      return side;
    }
  }
  return -1;
}

void Tracker::RememberPreviousLandmarks() {
  skinner_.SetPose(previous_);
  skinner_.LandmarkJacobians(previous_landmarks_, nullptr, nullptr);
}

double Tracker::RecoveryMotionPenalty() {
  if (history_ == 0 || options_.recovery_motion_penalty == 0) return 0;
  return options_.recovery_motion_penalty * LandmarkMotion(/*arms_only=*/true);
}

void Tracker::MirrorArm(int from, Eigen::VectorXd& pose) const {
  // The person's mirror plane is the model's x = 0 plane: M R M with M = diag(-1, 1, 1).
  const Eigen::Matrix3d flip = Eigen::Vector3d(-1, 1, 1).asDiagonal();
  for (const auto& [bone, mirror] : arm_mirror_[from]) {
    const int column = PoseColumn(model_, bone);
    const int target = PoseColumn(model_, mirror);
    if (column < 0 || target < 0) continue;
    const Eigen::Matrix3d& rest = model_.skeleton.rest_rotation[static_cast<std::size_t>(bone)];
    const Eigen::Matrix3d relative =
        rest * EulerToMatrix(EulerOrder::kXYZ, pose.segment<3>(column)) * rest.transpose();
    pose.segment<3>(target) = EulerForRelativeRotation(model_, mirror, flip * relative * flip);
  }
}

double Tracker::LandmarkMotion(bool arms_only) {
  skinner_.LandmarkJacobians(landmarks_, nullptr, nullptr);
  const Eigen::Index count = landmarks_.size() / 3;
  if (count == 0 || previous_landmarks_.size() != landmarks_.size()) return 0;
  double sum = 0;
  for (Eigen::Index j = 0; j < count; ++j)
    if (!arms_only || landmark_arm_side_[static_cast<std::size_t>(j)] >= 0)
      sum += (landmarks_.segment<3>(3 * j) - previous_landmarks_.segment<3>(3 * j)).norm();
  return sum / static_cast<double>(count);
}

bool Tracker::TryArmHypotheses(const Image<std::uint16_t>& depth, double depth_scale,
                               const PinholeCamera& camera, const FeatureObservations* features,
                               const std::string& source, Eigen::VectorXd& pose,
                               TrackerSummary& best_summary, double& extra_ms) {
  // A lost arm: the pose with one upper arm moved, scored by a render alone; per side, the
  // hypothesis that explains the largest part of the person mask gets tracked when that part is
  // large enough more than the pose as it is explains.
  RememberPreviousLandmarks();
  const FloorPlane* floor = floor_.found() ? &floor_ : nullptr;
  bool found = false;
  for (int side = 0; side < 2; ++side) {
    ArmHypotheses(pose, side);
    if (num_arm_starts_ == 0) continue;
    // The person grown from every hypothesis too (reach_mask_), with the best attempt's mask.
    seeds_.clear();
    for (std::size_t h = 0; h < num_arm_starts_; ++h) {
      skinner_.SetPose(arm_starts_[h]);
      skinner_.PoseVertices(posed_);
      for (int i = 0; i < model_.num_vertices(); i += options_.seed_vertex_stride)
        seeds_.push_back(posed_.segment<3>(3 * i).cast<float>());
    }
    segmenter_.SegmentFromSeeds(points_, floor, seeds_, &reach_mask_,
                                track_moving_ ? &background_m_ : nullptr);
    UniteMask(best_attempt_.mask, reach_mask_);
    mask_ = reach_mask_;
    RenderPose(pose);
    double explained = 0;
    DepthDiscrepancy(&explained, options_.recovery_arm_screen_tolerance_m);
    double best_explained = explained + options_.recovery_arm_min_explained_gain;
    int best_start = -1;
    for (std::size_t h = 0; h < num_arm_starts_; ++h) {
      RenderPose(arm_starts_[h]);
      DepthDiscrepancy(&explained, options_.recovery_arm_screen_tolerance_m);
      if (explained >= best_explained) {
        best_explained = explained;
        best_start = static_cast<int>(h);
      }
    }
    if (best_start < 0) continue;
    Eigen::VectorXd candidate = TrackFrame(depth, depth_scale, camera, features,
                                           arm_starts_[static_cast<std::size_t>(best_start)],
                                           /*with_smoothness=*/false, source);
    extra_ms += summary_.total_ms;
    // Scored as it would be kept: with the arm hidden longer mirrored (the solve ran without
    // the smoothness term that holds it).
    MirrorHiddenArm(candidate);
    skinner_.SetPose(candidate);
    // The tracked hypothesis against the best so far, on one mask, each charged for its motion.
    num_candidates_ = 0;
    const std::size_t arm =
        AddCandidate(candidate, options_.recovery_arm_motion_penalty * LandmarkMotion());
    const std::size_t kept = NewCandidate();
    Candidate& best = candidates_[kept];
    best.pose = pose;
    best.summary = best_summary;
    best.attempt = best_attempt_;
    skinner_.SetPose(pose);
    best.penalty = options_.recovery_arm_motion_penalty * LandmarkMotion();
    ScoreOnCommonMask(&reach_mask_);
    const Candidate& tracked = candidates_[arm];
    if (tracked.score < candidates_[kept].score &&
        tracked.explained >=
            candidates_[kept].explained + options_.recovery_arm_min_explained_gain) {
      best_summary = tracked.summary;
      pose = tracked.pose;
      best_attempt_ = tracked.attempt;
      found = true;
    }
  }
  return found;
}

std::size_t Tracker::NewCandidate() {
  const std::size_t index = num_candidates_++;
  if (candidates_.size() < num_candidates_) candidates_.resize(num_candidates_);
  return index;
}

std::size_t Tracker::AddCandidate(const Eigen::VectorXd& pose, double penalty) {
  const std::size_t index = NewCandidate();
  Candidate& c = candidates_[index];
  c.pose = pose;
  c.summary = summary_;
  c.penalty = penalty;
  SaveAttempt(c.attempt);
  return index;
}

std::size_t Tracker::ScoreOnCommonMask(const Image<std::uint8_t>* extra) {
  BODIES_CHECK(num_candidates_ > 0, "no candidate to score");
  common_mask_ = candidates_[0].attempt.mask;
  for (std::size_t k = 1; k < num_candidates_; ++k)
    UniteMask(candidates_[k].attempt.mask, common_mask_);
  if (extra) UniteMask(*extra, common_mask_);
  mask_ = common_mask_;
  std::size_t chosen = 0;
  for (std::size_t k = 0; k < num_candidates_; ++k) {
    Candidate& c = candidates_[k];
    RenderPose(c.pose);
    c.score = DepthDiscrepancy(&c.explained) + c.penalty;
    if (c.score < candidates_[chosen].score) chosen = k;
  }
  return chosen;
}

void Tracker::SaveAttempt(Attempt& attempt) const {
  attempt.mask = mask_;
  attempt.depth_contour.assign(depth_contour_.begin(), depth_contour_.end());
  attempt.surface_matches.assign(surface_matches_.begin(), surface_matches_.end());
  attempt.contour_matches.assign(contour_matches_.begin(), contour_matches_.end());
}

void Tracker::RestoreAttempt(const Attempt& attempt) {
  mask_ = attempt.mask;
  depth_contour_.assign(attempt.depth_contour.begin(), attempt.depth_contour.end());
  surface_matches_.assign(attempt.surface_matches.begin(), attempt.surface_matches.end());
  contour_matches_.assign(attempt.contour_matches.begin(), attempt.contour_matches.end());
}

void Tracker::KeepAttempt(const Attempt& attempt, const TrackerSummary& summary, double total_ms,
                          const Eigen::VectorXd& pose) {
  RestoreAttempt(attempt);
  summary_ = summary;
  summary_.total_ms = total_ms;
  RenderPose(pose);            // leave the skinner and the render at the kept pose
  if (options_.use_contour) {  // and the free space and contour grid at the kept mask
    ComputeFreeSpace();
    BuildContourGrid(depth_contour_);
  }
}

const FeatureObservations& Tracker::MirroredFeatures(const FeatureObservations& features) {
  mirrored_features_ = features;
  for (std::size_t j = 0; j < mirror_.size(); ++j) {
    if (mirror_[j] < 0) continue;
    const auto m = static_cast<std::size_t>(mirror_[j]);
    mirrored_features_.positions_in_camera[j] = features.positions_in_camera[m];
    mirrored_features_.confidence[j] = features.confidence[m];
  }
  return mirrored_features_;
}

template <typename Track>
void Tracker::KeepTheBetter(Attempt& saved, Eigen::VectorXd& pose, Track&& track) {
  const TrackerSummary kept = summary_;
  SaveAttempt(saved);
  const Eigen::VectorXd again = track();
  const double total_ms = kept.total_ms + summary_.total_ms;
  if (summary_.discrepancy_m < kept.discrepancy_m) {
    pose = again;
    summary_.total_ms = total_ms;
  } else {
    KeepAttempt(saved, kept, total_ms, pose);
  }
}

Eigen::VectorXd Tracker::TrackFirstFrame(const Image<std::uint16_t>& depth, double depth_scale,
                                         const PinholeCamera& camera,
                                         const FeatureObservations* features,
                                         const std::string& source, Eigen::VectorXd pose) {
  const auto track_from = [&](const Eigen::VectorXd& start) {
    return TrackFrame(depth, depth_scale, camera, features, start, /*with_smoothness=*/false,
                      source);
  };
  pose = track_from(pose);
  // The first solve moves the root from the blob's centroid (tens of centimetres) and bends
  // the limbs on the way; tracked again from the root it found with the joints at rest, the
  // better of the two (depth discrepancy) is kept.
  if (options_.first_frame_rest_retrack) {
    Eigen::VectorXd rest = pose;
    rest.tail(rest.size() - 6).setZero();
    KeepTheBetter(best_attempt_, pose, [&] { return track_from(rest); });
  }
  return pose;
}

Eigen::VectorXd Tracker::TrackNext(const Image<std::uint16_t>& depth, double depth_scale,
                                   const PinholeCamera& camera, const FeatureObservations* features,
                                   const std::string& source) {
  const Clock::time_point call_start = Clock::now();
  Eigen::VectorXd pose;
  if (history_ == 0) {
    if (lost_) ++lost_frames_;
    std::optional<Eigen::VectorXd> start =
        StartPose(depth, depth_scale, camera, features, source, options_.start_on_floor);
    if (!start) {
      // Nobody in view (yet): the frame is lost, and the next one looks again.
      summary_ = TrackerSummary();
      summary_.person_found = false;
      summary_.failure_reason = "no person found";
      summary_.total_ms = MillisecondsSince(call_start);
      return UprightPose(Eigen::Vector3d::UnitX());
    }
    const bool reacquiring = lost_;
    // Found again where they were hidden a moment ago (MayBeLostPerson's gate): they still stand
    // and face about as they did, which says more than the depth's front/back ambiguity.
    const bool resume = reacquiring && has_last_centre_ &&
                        lost_frames_ <= options_.reacquire_near_frames &&
                        last_pose_.size() == start->size();
    lost_ = false;
    if (resume) {
      const int torso = std::max(model_.FindLandmark("torso"), 0);
      skinner_.SetPose(*start);
      skinner_.LandmarkJacobians(landmarks_, nullptr, nullptr);
      Eigen::VectorXd resumed = last_pose_;
      resumed.head<3>() += landmarks_.segment<3>(3 * torso) - last_centre_;
      *start = resumed;
    }
    // Resumed, the frame is tracked as the next of the sequence (the features' labels checked
    // against the resumed pose, Eq. 8 towards it); else as a first frame.
    pose = resume ? TrackFrame(depth, depth_scale, camera, features, *start,
                               /*with_smoothness=*/true, source)
                  : TrackFirstFrame(depth, depth_scale, camera, features, source, *start);
    // The soles on the floor are the better start for a person standing still, not always for
    // one in mid-stride: the start from the blob's centroid alone is tracked too, and the better
    // by depth discrepancy kept (in first_frame_attempt_: TrackFirstFrame's own choices use
    // best_attempt_).
    if (options_.start_on_floor && floor_.found() && !features && !resume) {
      KeepTheBetter(first_frame_attempt_, pose, [&] {
        return TrackFirstFrame(
            depth, depth_scale, camera, features, source,
            *StartPose(depth, depth_scale, camera, features, source, /*on_floor=*/false));
      });
    }
    // Depth barely tells a person facing the camera from one facing away (the outline is almost
    // symmetric; the feet, the face and the seat tell): without landmarks the start turned half
    // a turn is tracked too, and the better by depth discrepancy kept. With landmarks the start
    // faces the camera: skeleton trackers start on a user who faces them, and on MSR Action3D
    // (facing, labels right) the turned start with swapped labels won on depth and put the
    // joints 13.7 cm off against 2.9.
    // Found again after a loss, the person may face any way, landmarks or not.
    if (options_.start_facing_away && (!features || reacquiring) && !resume) {
      const Eigen::Vector3d up = floor_.found() ? floor_.normal_in_camera.cast<double>().eval()
                                                : Eigen::Vector3d(0, -1, 0);
      const Eigen::VectorXd turned = TurnedPose(*start, up, std::numbers::pi);
      KeepTheBetter(first_frame_attempt_, pose, [&] {
        return TrackFirstFrame(depth, depth_scale, camera, nullptr, source, turned);
      });
    }
    // The starts hold both arms alike; one arm raised, or held otherwise, is looked for with the
    // recovery's arm hypotheses (charged for their motion from this frame's own pose).
    previous_ = pose;
    const double frame_ms = summary_.total_ms;
    TrackerSummary best_summary = summary_;
    double extra_ms = 0;
    SaveAttempt(best_attempt_);
    TryArmHypotheses(depth, depth_scale, camera, features, source, pose, best_summary, extra_ms);
    KeepAttempt(best_attempt_, best_summary, frame_ms + extra_ms, pose);
    summary_.reacquired = reacquiring;
  } else {
    MarkBonesOutOfView(camera, previous_);
    Eigen::VectorXd predicted = previous_;
    // Only the root: the body's global motion is smooth, while extrapolating joint angles would
    // accelerate a limb that no data holds (an arm hidden behind the torso) away.
    if (history_ >= 2)
      predicted.head<6>() += options_.prediction_gain * (previous_ - before_).head<6>();
    // An arm the last frame did not see starts from, and is held towards, the mirror image of
    // the arm it did see.
    MirrorHiddenArm(predicted);
    pose = TrackFrame(depth, depth_scale, camera, features, predicted, /*with_smoothness=*/true,
                      source);
  }
  recent_median_ = RecentMedian(recent_discrepancies_);
  recent_uncovered_ = RecentMedian(recent_uncovered_fractions_);
  std::string reason = FailureReason();
  if (!reason.empty()) {
    // Hypotheses, each tracked without the smoothness term (it would pull towards the failed
    // prediction); the best by depth discrepancy wins, the failed pose included.
    const double frame_ms = summary_.total_ms;
    std::vector<Eigen::VectorXd> starts;
    std::vector<double> yaws;  // |turn| of each start from the previous pose
    if (history_ > 0) {
      const Eigen::Vector3d up = floor_.found() ? floor_.normal_in_camera.cast<double>().eval()
                                                : Eigen::Vector3d(0, -1, 0);
      for (const double yaw : options_.recovery_yaw_offsets_rad) {
        starts.push_back(TurnedPose(previous_, up, yaw));
        yaws.push_back(std::abs(yaw));
        starts.push_back(starts.back());
        starts.back().tail(starts.back().size() - 6).setZero();
        yaws.push_back(std::abs(yaw));
      }
    }
    // The features' pose, when they place the torso (a skeleton tracker that lost the user
    // reports no joints).
    const int torso = model_.FindLandmark("torso");
    const bool features_start = features && torso >= 0 &&
                                features->positions_in_camera[torso].has_value() &&
                                features->confidence[torso] > 0;
    if (features_start) {
      starts.push_back(InitialPose(depth, depth_scale, camera, features, source));
      yaws.push_back(0);
      starts.push_back(
          InitialPose(depth, depth_scale, camera, &MirroredFeatures(*features), source));
      yaws.push_back(0);
    }
    double extra_ms = 0;
    num_candidates_ = 0;
    // Each candidate is charged for its arms' motion from the previous frame
    // (RecoveryMotionPenalty reads the skinner, set to the candidate's pose).
    if (history_ > 0) RememberPreviousLandmarks();
    skinner_.SetPose(pose);
    AddCandidate(pose, RecoveryMotionPenalty());  // the failed pose
    for (std::size_t h = 0; h < starts.size(); ++h) {
      const bool mirrored = features_start && h + 1 == starts.size();
      Eigen::VectorXd candidate =
          TrackFrame(depth, depth_scale, camera, mirrored ? &mirrored_features_ : features,
                     starts[h], /*with_smoothness=*/false, source);
      extra_ms += summary_.total_ms;
      HoldBonesOutOfView(candidate);
      MirrorHiddenArm(candidate);
      skinner_.SetPose(candidate);
      AddCandidate(candidate, options_.recovery_yaw_penalty_m * yaws[h] + RecoveryMotionPenalty());
    }
    const Candidate& chosen = candidates_[ScoreOnCommonMask(nullptr)];
    TrackerSummary best_summary = chosen.summary;
    pose = chosen.pose;
    best_attempt_ = chosen.attempt;
    if (history_ > 0)
      TryArmHypotheses(depth, depth_scale, camera, features, source, pose, best_summary, extra_ms);
    KeepAttempt(best_attempt_, best_summary, frame_ms + extra_ms, pose);
    summary_.recovery_attempted = true;
    summary_.recovered = FailureReason().empty();
    summary_.failure_reason = reason;
  } else if (history_ > 0 && options_.arm_check_interval > 0 &&
             ++frames_since_arm_check_ >= options_.arm_check_interval &&
             1 - summary_.coverage > options_.min_uncovered_fraction) {
    // An arm lost gradually never makes the uncovered fraction jump: look for it now and then.
    frames_since_arm_check_ = 0;
    const double frame_ms = summary_.total_ms;
    TrackerSummary best_summary = summary_;
    double extra_ms = 0;
    SaveAttempt(best_attempt_);
    const bool found = TryArmHypotheses(depth, depth_scale, camera, features, source, pose,
                                        best_summary, extra_ms);
    KeepAttempt(best_attempt_, best_summary, frame_ms + extra_ms, pose);
    summary_.arm_found = found;
  }
  // Which arms this frame saw: surface matches on the arm's vertices.
  int arm_matches[2] = {0, 0};
  for (const SurfaceCorrespondence& m : surface_matches_) {
    const int side = vertex_arm_side_[static_cast<std::size_t>(m.vertex)];
    if (side >= 0) ++arm_matches[side];
  }
  for (int side = 0; side < 2; ++side) {
    const bool hidden = options_.mirror_hidden_arm && !arm_mirror_[side].empty() &&
                        arm_matches[side] < options_.hidden_arm_max_matches;
    arm_unseen_frames_[side] = hidden ? arm_unseen_frames_[side] + 1 : 0;
  }
  // An arm the final pose does not see either takes the mirror image of the other
  // (mirror_hidden_arm); its few matches belonged to the arm as it was.
  if (const int side = MirrorHiddenArm(pose); side >= 0) {
    const auto on_arm = [&](const auto& match) {
      return vertex_arm_side_[static_cast<std::size_t>(match.vertex)] == side;
    };
    std::erase_if(surface_matches_, on_arm);
    std::erase_if(contour_matches_, on_arm);
    RenderPose(pose);
  }
  before_ = previous_;
  previous_ = pose;
  history_ = std::min(history_ + 1, 2);
  if (recent_discrepancies_.size() != static_cast<std::size_t>(options_.discrepancy_window))
    recent_discrepancies_.assign(static_cast<std::size_t>(options_.discrepancy_window), 0.0);
  if (recent_uncovered_fractions_.size() != recent_discrepancies_.size())
    recent_uncovered_fractions_.assign(recent_discrepancies_.size(), 0.0);
  const bool unrecovered = summary_.recovery_attempted && !summary_.recovered;
  unrecovered_run_ = unrecovered ? unrecovered_run_ + 1 : 0;
  if (!unrecovered) {
    const int torso = model_.FindLandmark("torso");
    if (torso >= 0) {
      skinner_.SetPose(pose);
      skinner_.LandmarkJacobians(landmarks_, nullptr, nullptr);
      last_centre_ = landmarks_.segment<3>(3 * torso);
      last_pose_ = pose;
      // A person last seen at the image's left or right edge walked out: they may come back
      // anywhere (MayBeLostPerson).
      has_last_centre_ = !MaskAtSideEdge();
    }
  }
  const bool reacquired = summary_.reacquired;
  // Only failed frames whose data is not where the model is count towards losing the person (a
  // discrepancy that jumped with the overlap intact is a tracking failure, not an absence), and
  // only a tracked frame starts the count again.
  failed_run_ = !unrecovered ? 0 : failed_run_ + (summary_.overlap < options_.min_overlap);
  if (options_.lost_after_frames > 0 && failed_run_ >= options_.lost_after_frames) {
    failed_run_ = 0;
    // The person is gone: the next frames search for them (MayBeLostPerson).
    lost_ = true;
    lost_frames_ = 0;
    history_ = 0;
  }
  if (!unrecovered || unrecovered_run_ > options_.max_unrecovered_frames) {
    const auto slot = static_cast<std::size_t>(discrepancy_count_ % options_.discrepancy_window);
    recent_discrepancies_[slot] = summary_.discrepancy_m;
    recent_uncovered_fractions_[slot] = 1 - summary_.coverage;
    ++discrepancy_count_;
  }
  summary_.reacquired = reacquired;
  summary_.total_ms = MillisecondsSince(call_start);
  return pose;
}

bool Tracker::MaskAtSideEdge() const {
  const int margin = std::max(options_.border_margin_px, 1);
  for (int y = 0; y < mask_.height(); ++y) {
    const std::uint8_t* row = mask_.row(y);
    for (int x = 0; x < margin && x < mask_.width(); ++x)
      if (row[x] || row[mask_.width() - 1 - x]) return true;
  }
  return false;
}

bool Tracker::MayBeLostPerson(const PersonBlob& blob) const {
  if (!lost_ || !has_last_centre_ || lost_frames_ > options_.reacquire_near_frames) return true;
  const Eigen::Vector3d up =
      floor_.found() ? floor_.normal_in_camera.cast<double>().eval() : Eigen::Vector3d(0, -1, 0);
  Eigen::Vector3d centre = blob.centroid_in_camera;
  centre += options_.surface_to_centre_depth_m * centre.normalized();
  const Eigen::Vector3d offset = centre - last_centre_;
  return (offset - offset.dot(up) * up).norm() <= options_.reacquire_radius_m;
}

void Tracker::MarkBonesOutOfView(const PinholeCamera& camera, const Eigen::VectorXd& pose) {
  skinner_.SetPose(pose);
  skinner_.PoseVertices(posed_);
  bone_in_view_.assign(bone_vertices_.size(), 0);
  for (int v = 0; v < model_.num_vertices(); ++v) {
    const int bone = vertex_bone_[static_cast<std::size_t>(v)];
    const Eigen::Vector3d p = posed_.segment<3>(3 * v);
    if (bone < 0 || !(p.z() > 0)) continue;
    const Eigen::Vector2d pixel = camera.Project(p);
    if (pixel.x() >= 0 && pixel.y() >= 0 && pixel.x() <= camera.width - 1 &&
        pixel.y() <= camera.height - 1)
      ++bone_in_view_[static_cast<std::size_t>(bone)];
  }
  bone_out_of_view_.assign(bone_vertices_.size(), 0);
  for (std::size_t bone = 0; bone < bone_vertices_.size(); ++bone) {
    bone_out_of_view_[bone] =
        bone_vertices_[bone] > 0 && bone_in_view_[bone] <= kOutOfViewShare * bone_vertices_[bone];
  }
  held_pose_ = pose;
}

void Tracker::HoldBonesOutOfView(Eigen::VectorXd& pose) const {
  if (held_pose_.size() != pose.size()) return;
  for (std::size_t bone = 0; bone < bone_out_of_view_.size(); ++bone) {
    const int column = bone_out_of_view_[bone] ? PoseColumn(model_, static_cast<int>(bone)) : -1;
    if (column >= 6) pose.segment<3>(column) = held_pose_.segment<3>(column);
  }
}

Eigen::VectorXd Tracker::TrackFrame(const Image<std::uint16_t>& depth, double depth_scale,
                                    const PinholeCamera& camera,
                                    const FeatureObservations* features,
                                    const Eigen::VectorXd& previous_pose, bool with_smoothness,
                                    const std::string& source) {
  BODIES_CHECK(previous_pose.size() == model_.pose_size(), "previous pose of the wrong size");
  summary_ = TrackerSummary();
  const Clock::time_point frame_start = Clock::now();
  const Eigen::Isometry3d identity = Eigen::Isometry3d::Identity();

  // --- preprocessing: points, floor, person mask seeded by the previous pose, contour ---
  Preprocess(depth, depth_scale, camera, source);
  skinner_.SetPose(previous_pose);
  skinner_.PoseVertices(posed_);
  seeds_.clear();
  for (int i = 0; i < model_.num_vertices(); i += options_.seed_vertex_stride)
    seeds_.push_back(posed_.segment<3>(3 * i).cast<float>());
  if (features) {
    for (const auto& position : features->positions_in_camera)
      if (position) seeds_.push_back(position->cast<float>());
  }
  const FloorPlane* floor = floor_.found() ? &floor_ : nullptr;
  summary_.mask_pixels = segmenter_.SegmentFromSeeds(points_, floor, seeds_, &mask_,
                                                     track_moving_ ? &background_m_ : nullptr);
  // Nothing at the previous pose: the person search's region (the start's evidence), if any.
  if (summary_.mask_pixels == 0) {
    const PersonStart found = SearchPerson();
    summary_.mask_pixels = found.found ? found.blob.pixels : 0;
    if (!found.found) mask_.Fill(0);
  }
  contour_extractor_.Extract(points_.depth_m(), mask_, &depth_contour_);
  if (options_.use_contour) {
    ComputeFreeSpace();
    BuildContourGrid(depth_contour_);
  }
  summary_.preprocess_ms = MillisecondsSince(frame_start);

  // --- IK on the features alone (Eq. 1 + prior), from the previous pose ---
  Eigen::VectorXd pose = previous_pose;
  if (with_smoothness) {
    problem_.smoothness().SetPreviousPose(previous_pose);
    // An arm the last frame did not see is held harder (hidden_arm_smoothness_scale).
    smoothness_scale_.setOnes(previous_pose.size());
    bool scaled = false;
    for (int side = 0; side < 2; ++side) {
      if (arm_unseen_frames_[side] == 0) continue;
      for (const auto& [bone, mirror] : arm_mirror_[side]) {
        const int column = PoseColumn(model_, bone);
        if (column < 0) continue;
        smoothness_scale_.segment<3>(column).setConstant(options_.hidden_arm_smoothness_scale);
        scaled = true;
      }
    }
    // So is every bone the previous pose put outside the image (MarkBonesOutOfView).
    for (std::size_t bone = 0; bone < bone_out_of_view_.size(); ++bone) {
      const int column = bone_out_of_view_[bone] ? PoseColumn(model_, static_cast<int>(bone)) : -1;
      if (column < 6) continue;
      smoothness_scale_.segment<3>(column).setConstant(options_.hidden_arm_smoothness_scale);
      scaled = true;
    }
    if (scaled) {
      problem_.smoothness().SetColumnScale(smoothness_scale_);
    } else {
      problem_.smoothness().ClearColumnScale();
    }
  } else {
    problem_.smoothness().ClearPreviousPose();
  }
  problem_.surface().SetCorrespondences({}, model_, identity);
  problem_.contour().SetCorrespondences({}, model_, camera_, identity);
  GateFeatures(features, /*gate=*/with_smoothness);
  problem_.features().SetObservations(model_, gated_features_, identity);
  LevenbergMarquardtSummary solve;
  Clock::time_point stage = Clock::now();
  if (problem_.features().num_present() > 0) {
    SetFeatureWeight(0);
    problem_.set_solver_options(ik_solver_);
    solve = problem_.Solve(pose);
    summary_.iterations += solve.iterations;
  }
  summary_.ik_ms = MillisecondsSince(stage);

  // --- outer iterations: new correspondences, then LM over every term ---
  problem_.set_solver_options(inner_solver_);
  for (int k = 1; k <= options_.outer_iterations; ++k) {
    stage = Clock::now();
    RenderPose(pose);
    if (options_.use_surface) {
      ComputeVertexNormals();
      FindSurfaceCorrespondences();
    }
    if (options_.use_contour) FindContourCorrespondences();
    problem_.surface().SetCorrespondences(surface_matches_, model_, identity);
    problem_.contour().SetCorrespondences(contour_matches_, model_, camera_, identity);
    summary_.surface_correspondences = problem_.surface().size();
    summary_.contour_correspondences = problem_.contour().size();
    summary_.correspondences_ms += MillisecondsSince(stage);

    stage = Clock::now();
    SetFeatureWeight(k);
    solve = problem_.Solve(pose);
    summary_.iterations += solve.iterations;
    summary_.solve_ms += MillisecondsSince(stage);
  }

  RenderPose(pose);
  summary_.overlap = Overlap();
  summary_.discrepancy_m = DepthDiscrepancy(&summary_.explained);
  summary_.reliable = summary_.overlap >= options_.min_overlap;
  summary_.energy = problem_.Cost(pose);
  summary_.termination = solve.termination;
  summary_.total_ms = MillisecondsSince(frame_start);
  return pose;
}

void Tracker::SetFeatureWeight(int k) {
  const double weight = options_.feature_schedule.WeightAt(k);
  const double held = options_.hidden_arm_feature_weight;
  const bool unseen[2] = {arm_unseen_frames_[0] > 0, arm_unseen_frames_[1] > 0};
  // TrackFrame sets gated_features_ before the IK. The schedule never rises again (decay <= 1),
  // so once an iteration has held the unseen arm every later one does: the plain case only ever
  // comes first, with those observations still in place.
  if (!(held > weight) || !(unseen[0] || unseen[1])) {
    problem_.features().set_weight(weight);
    return;
  }
  weighted_features_ = gated_features_;
  for (std::size_t j = 0; j < weighted_features_.confidence.size(); ++j) {
    const int side = landmark_arm_side_[j];
    if (side < 0 || !unseen[side]) weighted_features_.confidence[j] *= weight / held;
  }
  problem_.features().set_weight(held);
  problem_.features().SetObservations(model_, weighted_features_, Eigen::Isometry3d::Identity());
}

}  // namespace bodies
