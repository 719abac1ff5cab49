#include "measure/measurements.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include "core/error.h"
#include "measure/polygon.h"

namespace bodies {
namespace {

// The model landmarks the definitions are anchored on, in this order.
enum AnchorIndex {
  kLeftShoulder,
  kRightShoulder,
  kLeftElbow,
  kRightElbow,
  kLeftHip,
  kRightHip,
  kLeftKnee,
  kRightKnee,
  kNumAnchors
};
constexpr const char* kAnchorNames[kNumAnchors] = {"left_shoulder", "right_shoulder", "left_elbow",
                                                   "right_elbow",   "left_hip",       "right_hip",
                                                   "left_knee",     "right_knee"};
constexpr double kCmPerM = 100.0;

std::string Cm(double metres) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f cm", metres * kCmPerM);
  return text;
}

// Where the line through a and b crosses the plane y = height (a.y() != b.y()).
Eigen::Vector3d PointAtHeight(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double height) {
  return a + (b - a) * ((height - a.y()) / (b.y() - a.y()));
}

Eigen::Vector2d Horizontal(const Eigen::Vector3d& p) { return {p.x(), p.z()}; }

}  // namespace

void MeasureOptions::Check() const {
  if (!(grid_step_m > 0) || !(landmark_tolerance_m > 0) || !(index_band_m > 0) ||
      !(buttock_plateau_m >= 0) || !(slicer.min_contour_perimeter_m >= 0)) {
    ThrowInputError("measure options", "grid step, tolerances and bands must be positive");
  }
}

struct BodyMeasurer::Anchors {
  Eigen::Vector3d at[kNumAnchors];
  Eigen::Vector3d hip_centre;
  Eigen::Vector3d shoulder_centre;
  double sole = 0;  // lowest body vertex height, model frame
  double top = 0;

  // The torso axis (hip-joint centre to shoulder-joint centre) in the plane y = height.
  Eigen::Vector2d TorsoPoint(double height) const {
    return Horizontal(PointAtHeight(hip_centre, shoulder_centre, height));
  }
};

BodyMeasurer::BodyMeasurer(const BodyModel& model, const MeasureOptions& options)
    : model_(model),
      options_(options),
      slicer_(model.triangles, model.num_vertices(), options.slicer) {
  options_.Check();
  for (int a = 0; a < kNumAnchors; ++a) {
    const int index = model.FindLandmark(kAnchorNames[a]);
    if (index < 0) {
      Fail(std::string("measurements need the landmark '") + kAnchorNames[a] +
           "', which the model lacks (not a person-like model)");
    }
    landmark_index_.push_back(index);
  }

  // Arm bones: each upper-arm bone and its descendants (BodyPartOfBones).
  const std::vector<BodyPart> bone_part = BodyPartOfBones(model);
  std::vector<std::uint8_t> is_arm_bone(model.num_bones(), 0);
  for (int bone = 0; bone < model.num_bones(); ++bone) {
    is_arm_bone[bone] =
        bone_part[bone] == BodyPart::kLeftArm || bone_part[bone] == BodyPart::kRightArm;
  }

  // Dominant bone of each triangle: the largest weight summed over its three corners.
  std::vector<double> bone_sum(model.num_bones(), 0.0);
  std::vector<int> touched;
  is_arm_.assign(model.num_triangles(), 0);
  std::vector<std::uint8_t> used(model.num_vertices(), 0);
  for (int t = 0; t < model.num_triangles(); ++t) {
    touched.clear();
    for (int k = 0; k < 3; ++k) {
      const int vertex = model.triangles[t][k];
      used[vertex] = 1;
      for (int w = model.weight_offset[vertex]; w < model.weight_offset[vertex + 1]; ++w) {
        const int bone = model.weight_bone[w];
        if (bone_sum[bone] == 0.0) touched.push_back(bone);
        bone_sum[bone] += model.weight_value[w];
      }
    }
    int dominant = -1;
    for (const int bone : touched) {
      if (dominant < 0 || bone_sum[bone] > bone_sum[dominant]) dominant = bone;
    }
    for (const int bone : touched) bone_sum[bone] = 0.0;
    is_arm_[t] = dominant >= 0 && is_arm_bone[dominant];
    all_ids_.push_back(t);
    (is_arm_[t] ? arm_ids_ : non_arm_ids_).push_back(t);
  }
  for (int i = 0; i < model.num_vertices(); ++i) {
    if (used[i]) used_vertices_.push_back(i);
  }
  if (used_vertices_.empty()) Fail("the model has no triangles to measure");
}

void BodyMeasurer::Fail(const std::string& problem) const {
  ThrowInputError(model_.name.empty() ? std::string("body model") : model_.name, problem);
}

bool BodyMeasurer::ThighsSeparate(double height, const Anchors& anchors) {
  slicer_.Slice(vertices_, non_arm_index_.Candidates(height), SlicePlane::Horizontal(height),
                section_);
  const int left = section_.FindContaining(
      Horizontal(PointAtHeight(anchors.at[kLeftHip], anchors.at[kLeftKnee], height)));
  const int right = section_.FindContaining(
      Horizontal(PointAtHeight(anchors.at[kRightHip], anchors.at[kRightKnee], height)));
  return left >= 0 && right >= 0 && left != right;
}

bool BodyMeasurer::SingleContour(double height) {
  slicer_.Slice(vertices_, all_index_.Candidates(height), SlicePlane::Horizontal(height), section_);
  return section_.size() == 1;
}

double BodyMeasurer::TorsoGirth(double height, const Anchors& anchors) {
  slicer_.Slice(vertices_, all_index_.Candidates(height), SlicePlane::Horizontal(height), section_);
  const int torso = section_.FindContaining(anchors.TorsoPoint(height));
  if (torso < 0) return std::numeric_limits<double>::quiet_NaN();
  return ConvexHullPerimeter(section_.Points(torso), hull_scratch_);
}

double BodyMeasurer::BackwardReach(double height) {
  slicer_.Slice(vertices_, non_arm_index_.Candidates(height), SlicePlane::Horizontal(height),
                section_);
  double reach = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& p : section_.points) reach = std::max(reach, -p.y());  // -Z
  return reach;
}

double BodyMeasurer::LimbGirth(const Eigen::Vector3d& point, const Eigen::Vector3d& axis,
                               std::span<const int> triangle_ids, const char* site) {
  slicer_.Slice(vertices_, triangle_ids, SlicePlane::Through(point, axis), section_);
  const int limb = section_.FindContaining(Eigen::Vector2d::Zero());
  if (limb < 0) {
    Fail(std::string("no ") + site + " contour encloses the bone axis in its measuring plane");
  }
  return ConvexHullPerimeter(section_.Points(limb), hull_scratch_);
}

Measurements BodyMeasurer::Measure(const Eigen::VectorXd& shape) {
  const int num_shapes = model_.num_shapes();
  if (shape.size() != 0 && shape.size() != num_shapes) {
    Fail("shape has " + std::to_string(shape.size()) + " weights, the model has " +
         std::to_string(num_shapes));
  }
  const bool shaped = shape.size() != 0 && num_shapes != 0;
  vertices_ = model_.vertex_mean;
  if (shaped) vertices_.noalias() += model_.vertex_basis * shape;
  if (!vertices_.allFinite()) Fail("the rest vertices of this shape are not finite");

  Anchors anchors;
  for (int a = 0; a < kNumAnchors; ++a) {
    const Landmark& landmark = model_.landmarks[landmark_index_[a]];
    anchors.at[a] = landmark.mean;
    if (shaped) anchors.at[a] += landmark.basis * shape;
    if (!anchors.at[a].allFinite()) {
      Fail(std::string("landmark '") + kAnchorNames[a] + "' is not finite");
    }
  }
  anchors.hip_centre = 0.5 * (anchors.at[kLeftHip] + anchors.at[kRightHip]);
  anchors.shoulder_centre = 0.5 * (anchors.at[kLeftShoulder] + anchors.at[kRightShoulder]);
  anchors.sole = std::numeric_limits<double>::infinity();
  anchors.top = -anchors.sole;
  for (const int i : used_vertices_) {
    anchors.sole = std::min(anchors.sole, vertices_[3 * i + 1]);
    anchors.top = std::max(anchors.top, vertices_[3 * i + 1]);
  }
  const double hip_y = anchors.hip_centre.y();
  const double shoulder_y = anchors.shoulder_centre.y();
  const double knee_y = std::max(anchors.at[kLeftKnee].y(), anchors.at[kRightKnee].y());
  for (const auto& [hip, knee] :
       {std::pair{kLeftHip, kLeftKnee}, std::pair{kRightHip, kRightKnee}}) {
    if (!(anchors.at[knee].y() < anchors.at[hip].y())) {
      Fail(std::string("landmark '") + kAnchorNames[knee] + "' is not below '" + kAnchorNames[hip] +
           "' (the body must stand upright, +Y up)");
    }
  }
  if (!(shoulder_y > hip_y)) Fail("the shoulder landmarks are not above the hip landmarks");

  all_index_.Build(vertices_, model_.triangles, all_ids_, options_.index_band_m);
  non_arm_index_.Build(vertices_, model_.triangles, non_arm_ids_, options_.index_band_m);

  const double step = options_.grid_step_m;
  auto grid = [&](long k) { return anchors.sole + static_cast<double>(k) * step; };
  // Scans planes from `start` (itself first) over the grid towards `stop` (direction -1 down,
  // +1 up) for the first where `holds`, then bisects the bracket down to the landmark tolerance
  // and returns the end where it holds.
  auto scan = [&](double start, double stop, int direction, auto&& holds) -> std::optional<double> {
    if (holds(start)) return start;
    const double from_sole = (start - anchors.sole) / step;
    long k = direction < 0 ? static_cast<long>(std::ceil(from_sole)) - 1
                           : static_cast<long>(std::floor(from_sole)) + 1;
    double fails = start;
    for (;; k += direction) {
      const double height = grid(k);
      if (direction < 0 ? height < stop : height > stop) return std::nullopt;
      if (holds(height)) {
        double found = height;
        while (std::abs(found - fails) > options_.landmark_tolerance_m) {
          const double middle = 0.5 * (found + fails);
          (holds(middle) ? found : fails) = middle;
        }
        return found;
      }
      fails = height;
    }
  };
  // Calls visit(height) for `low`, the grid heights strictly between, and `high`.
  auto band = [&](double low, double high, auto&& visit) {
    visit(low);
    for (long k = static_cast<long>(std::floor((low - anchors.sole) / step)) + 1; grid(k) < high;
         ++k) {
      visit(grid(k));
    }
    if (high > low) visit(high);
  };

  // y_c: scan down from the hip-joint centre to the knees.
  const std::optional<double> crotch =
      scan(hip_y, knee_y, -1, [&](double y) { return ThighsSeparate(y, anchors); });
  if (!crotch) {
    const std::string range = "from the hip joints (" + Cm(hip_y - anchors.sole) +
                              ") down to the knees (" + Cm(knee_y - anchors.sole) + ")";
    Fail("crotch height not found: the thigh axes stay in one non-arm contour " + range);
  }
  // y_a: scan up from halfway between hip and shoulder joints to the shoulder joints.
  const std::optional<double> armpit =
      scan(0.5 * (hip_y + shoulder_y), shoulder_y, +1, [&](double y) { return SingleContour(y); });
  if (!armpit) {
    const std::string limit = "below the shoulder joints (" + Cm(shoulder_y - anchors.sole) + ")";
    Fail("armpit height not found: the cross-section never becomes a single contour " + limit);
  }

  Measurements m;
  // Chest: the torso contour 3 cm below the armpit.
  const double chest_y = *armpit - options_.chest_below_armpit_m;
  const double chest = TorsoGirth(chest_y, anchors);
  if (!std::isfinite(chest)) Fail("no contour encloses the torso axis at the chest plane");

  // Waist: the smallest torso girth from the hip joints up to the chest plane.
  if (chest_y < hip_y) Fail("the chest plane (armpit - 3 cm) lies below the hip joints");
  double waist = std::numeric_limits<double>::infinity();
  double waist_y = hip_y;
  band(hip_y, chest_y, [&](double y) {
    const double girth = TorsoGirth(y, anchors);
    if (girth < waist) {
      waist = girth;
      waist_y = y;
    }
  });
  if (!std::isfinite(waist)) Fail("no contour encloses the torso axis between hips and chest");

  // y_b: centre of the run of planes around the greatest backward reach, from y_c to the waist.
  std::vector<std::pair<double, double>> reach;  // (height, reach), ascending heights
  band(*crotch, std::max(*crotch, waist_y),
       [&](double y) { reach.emplace_back(y, BackwardReach(y)); });
  std::size_t peak = 0;
  for (std::size_t i = 1; i < reach.size(); ++i) {
    if (reach[i].second > reach[peak].second) peak = i;
  }
  if (!std::isfinite(reach[peak].second)) Fail("buttock height not found: no non-arm section");
  const double plateau = reach[peak].second - options_.buttock_plateau_m;
  std::size_t first = peak;
  std::size_t last = peak;
  while (first > 0 && reach[first - 1].second >= plateau) --first;
  while (last + 1 < reach.size() && reach[last + 1].second >= plateau) ++last;
  const double buttock_y = 0.5 * (reach[first].first + reach[last].first);

  // Hips: all non-arm contours at y_b together.
  slicer_.Slice(vertices_, non_arm_index_.Candidates(buttock_y), SlicePlane::Horizontal(buttock_y),
                section_);
  const double hips = ConvexHullPerimeter(section_.points, hull_scratch_);

  // Thighs: perpendicular to hip -> knee through the bone point at y_c - 3 cm.
  const double thigh_y = *crotch - options_.thigh_below_crotch_m;
  double thigh[2];
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3d& hip = anchors.at[side == 0 ? kLeftHip : kRightHip];
    const Eigen::Vector3d& knee = anchors.at[side == 0 ? kLeftKnee : kRightKnee];
    thigh[side] = LimbGirth(PointAtHeight(hip, knee, thigh_y), knee - hip, non_arm_ids_,
                            side == 0 ? "left thigh" : "right thigh");
  }
  // Upper arms: perpendicular to shoulder -> elbow through their midpoint, arm triangles.
  double upper_arm[2];
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3d& shoulder = anchors.at[side == 0 ? kLeftShoulder : kRightShoulder];
    const Eigen::Vector3d& elbow = anchors.at[side == 0 ? kLeftElbow : kRightElbow];
    if (!((elbow - shoulder).norm() > 0)) Fail("the shoulder and elbow landmarks coincide");
    upper_arm[side] = LimbGirth(0.5 * (shoulder + elbow), elbow - shoulder, arm_ids_,
                                side == 0 ? "left upper arm" : "right upper arm");
  }

  m.chest_cm = kCmPerM * chest;
  m.waist_cm = kCmPerM * waist;
  m.hips_cm = kCmPerM * hips;
  m.thigh_left_cm = kCmPerM * thigh[0];
  m.thigh_right_cm = kCmPerM * thigh[1];
  m.thigh_cm = 0.5 * (m.thigh_left_cm + m.thigh_right_cm);
  m.upper_arm_left_cm = kCmPerM * upper_arm[0];
  m.upper_arm_right_cm = kCmPerM * upper_arm[1];
  m.upper_arm_cm = 0.5 * (m.upper_arm_left_cm + m.upper_arm_right_cm);
  m.height_cm = kCmPerM * (anchors.top - anchors.sole);
  m.crotch_height_cm = kCmPerM * (*crotch - anchors.sole);
  m.armpit_height_cm = kCmPerM * (*armpit - anchors.sole);
  m.buttock_height_cm = kCmPerM * (buttock_y - anchors.sole);
  m.waist_height_cm = kCmPerM * (waist_y - anchors.sole);
  m.chest_height_cm = kCmPerM * (chest_y - anchors.sole);
  return m;
}

Measurements MeasureBody(const BodyModel& model, const Eigen::VectorXd& shape,
                         const MeasureOptions& options) {
  BodyMeasurer measurer(model, options);
  return measurer.Measure(shape);
}

nlohmann::json MeasurementsToJson(const Measurements& m) {
  return {{"upper_arm", m.upper_arm_cm}, {"thigh", m.thigh_cm}, {"chest", m.chest_cm},
          {"waist", m.waist_cm},         {"hips", m.hips_cm},   {"height", m.height_cm}};
}

nlohmann::json LandmarkHeightsToJson(const Measurements& m) {
  return {{"crotch", m.crotch_height_cm},
          {"armpit", m.armpit_height_cm},
          {"buttock", m.buttock_height_cm},
          {"waist", m.waist_height_cm},
          {"chest", m.chest_height_cm}};
}

nlohmann::json SideMeasurementsToJson(const Measurements& m) {
  return {{"upper_arm_left", m.upper_arm_left_cm},
          {"upper_arm_right", m.upper_arm_right_cm},
          {"thigh_left", m.thigh_left_cm},
          {"thigh_right", m.thigh_right_cm}};
}

}  // namespace bodies
