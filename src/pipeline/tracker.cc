#include "pipeline/tracker.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/rotation.h"

namespace bodies {
namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// A person's left-minus-right shoulder vector shorter than this gives no usable facing direction.
constexpr double kMinShoulderSpanM = 0.05;

}  // namespace

void TrackerOptions::Check() const {
  problem.Check();
  feature_schedule.Check();
  normals.Check();
  segmentation.Check();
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
  require(max_contour_normal_angle_rad > 0 && max_contour_normal_angle_rad <= M_PI,
          "max_contour_normal_angle_rad must be in (0, pi]");
  require(max_feature_jump_m >= 0, "max_feature_jump_m must be >= 0");
  require(min_overlap >= 0 && min_overlap <= 1, "min_overlap must be in [0, 1]");
  require(surface_to_centre_depth_m >= 0, "surface_to_centre_depth_m must be >= 0");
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

Eigen::VectorXd Tracker::InitialPose(const Image<std::uint16_t>& depth, double depth_scale,
                                     const PinholeCamera& camera,
                                     const FeatureObservations* features,
                                     const std::string& source) {
  Preprocess(depth, depth_scale, camera, source);
  const FloorPlane* floor = floor_.found() ? &floor_ : nullptr;
  const Eigen::Vector3d up =
      floor ? floor_.normal_in_camera.cast<double>().eval() : Eigen::Vector3d(0, -1, 0);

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
  if (present(left_shoulder) && present(right_shoulder)) {
    const Eigen::Vector3d span = *features->positions_in_camera[left_shoulder] -
                                 *features->positions_in_camera[right_shoulder];
    if ((span - span.dot(up) * up).norm() > kMinShoulderSpanM) left = span;
  }
  left = (left - left.dot(up) * up).normalized();
  Eigen::Matrix3d camera_from_model_rotation;
  camera_from_model_rotation.col(0) = left;
  camera_from_model_rotation.col(1) = up;
  camera_from_model_rotation.col(2) = left.cross(up);

  Eigen::VectorXd pose = Eigen::VectorXd::Zero(model_.pose_size());
  pose.segment<3>(3) = MatrixToEuler(EulerOrder::kYXZ, camera_from_model_rotation);
  skinner_.SetPose(pose);

  // Root translation moves every point by the same vector (skinning.h).
  if (present(torso)) {
    skinner_.LandmarkJacobians(landmarks_, nullptr, nullptr);
    pose.head<3>() = *features->positions_in_camera[torso] - landmarks_.segment<3>(3 * torso);
    return pose;
  }
  const int pixels = segmenter_.SegmentStandingPerson(points_, floor, &mask_);
  if (pixels == 0) ThrowInputError(source, "no standing person found to start tracking from");
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int y = 0; y < mask_.height(); ++y) {
    for (int x = 0; x < mask_.width(); ++x) {
      if (mask_(x, y) != 0) centroid += points_.points()(x, y).cast<double>();
    }
  }
  centroid /= pixels;
  centroid += options_.surface_to_centre_depth_m * centroid.normalized();
  skinner_.PoseVertices(posed_);
  Eigen::Vector3d model_centroid = Eigen::Vector3d::Zero();
  for (int i = 0; i < model_.num_vertices(); ++i) model_centroid += posed_.segment<3>(3 * i);
  model_centroid /= model_.num_vertices();
  pose.head<3>() = centroid - model_centroid;
  return pose;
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
      const auto& own = features->positions_in_camera[j];
      const auto& other = features->positions_in_camera[static_cast<std::size_t>(partner)];
      if (partner < 0 || !own || !other) continue;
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
    surface_matches_.push_back({i, point, normal_d, 1.0});
  }
}

void Tracker::FindContourCorrespondences() {
  // §2.4: each silhouette vertex of the render is paired with the nearest depth-contour pixel
  // whose 2D normal points the same way (an arm's left edge never matches its right edge).
  silhouette_extractor_.Extract(render_.triangle_id, render_.barycentric, model_.triangles,
                                &silhouette_);
  contour_matches_.clear();
  const double min_cos = std::cos(options_.max_contour_normal_angle_rad);
  const double max_distance2 = options_.max_contour_distance_px * options_.max_contour_distance_px;
  for (const SilhouetteVertex& s : silhouette_) {
    double best = max_distance2;
    int best_index = -1;
    for (std::size_t c = 0; c < depth_contour_.size(); ++c) {
      const ContourPixel& p = depth_contour_[c];
      if (p.normal.dot(s.normal) < min_cos) continue;
      const double d2 = (p.pixel.cast<float>() - s.pixel).squaredNorm();
      if (d2 < best) {
        best = d2;
        best_index = static_cast<int>(c);
      }
    }
    if (best_index < 0) continue;
    const ContourPixel& p = depth_contour_[best_index];
    contour_matches_.push_back(
        {s.vertex, p.pixel.cast<double>(), p.normal.cast<double>().normalized(), 1.0});
  }
}

double Tracker::Overlap() const {
  int rendered = 0;
  int on_mask = 0;
  for (int y = 0; y < render_.triangle_id.height(); ++y) {
    const std::int32_t* ids = render_.triangle_id.row(y);
    const std::uint8_t* mask = mask_.row(y);
    for (int x = 0; x < render_.triangle_id.width(); ++x) {
      if (ids[x] < 0) continue;
      ++rendered;
      if (mask[x] != 0) ++on_mask;
    }
  }
  return rendered > 0 ? static_cast<double>(on_mask) / rendered : 0.0;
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
  summary_.mask_pixels = segmenter_.SegmentFromSeeds(points_, floor, seeds_, &mask_);
  if (summary_.mask_pixels == 0)
    summary_.mask_pixels = segmenter_.SegmentStandingPerson(points_, floor, &mask_);
  contour_extractor_.Extract(points_.depth_m(), mask_, &depth_contour_);
  summary_.preprocess_ms = MillisecondsSince(frame_start);

  // --- IK on the features alone (Eq. 1 + prior), from the previous pose ---
  Eigen::VectorXd pose = previous_pose;
  if (with_smoothness) {
    problem_.smoothness().SetPreviousPose(previous_pose);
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
    problem_.features().set_weight(options_.feature_schedule.WeightAt(0));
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
    problem_.features().set_weight(options_.feature_schedule.WeightAt(k));
    solve = problem_.Solve(pose);
    summary_.iterations += solve.iterations;
    summary_.solve_ms += MillisecondsSince(stage);
  }

  RenderPose(pose);
  summary_.overlap = Overlap();
  summary_.reliable = summary_.overlap >= options_.min_overlap;
  summary_.energy = problem_.Cost(pose);
  summary_.termination = solve.termination;
  summary_.total_ms = MillisecondsSince(frame_start);
  return pose;
}

}  // namespace bodies
