#pragma once

// Body measurements on the rest-pose (A-pose) body of any BodyModel (DESIGN.md "Measurements
// (topology-independent definitions)"; the paper's Table 1 reports arm, chest, hips, leg, waist).
//
// Up is +Y, the body faces +Z, +X is the person's left (BodyModel's frame). Heights are measured
// from the soles (the lowest mesh vertex). Circumferences are convex-hull perimeters of chosen
// contours of plane cross-sections (cross_section.h). The anchors are the model's shoulder, elbow,
// hip and knee landmarks (TrackerJointNames()) and three geometric landmarks found by scanning
// planes on a 2 mm grid from the soles and refining by bisection:
//   y_c (crotch): scanning down from the hip-joint centre, the first plane where the two thigh
//       axis points lie in different contours of the non-arm triangles;
//   y_a (armpit): scanning up from halfway between the hip- and shoulder-joint centres, the first
//       plane whose cross-section (all triangles) is a single contour;
//   y_b (buttock): the centre of the run of planes in [y_c, waist height] whose backward (-Z)
//       reach of the non-arm section is within 2 mm of the greatest reach.
// Arm triangles are those whose dominant bone (largest weight summed over the three corners) is
// the upper arm or one of its descendants. The upper-arm bone is the ancestor-or-self of the elbow
// landmark's bone whose rest head lies nearest to the shoulder landmark, so a rig that attaches
// the shoulder landmark to the clavicle still puts the clavicle in the torso.
//
// Sites (the "torso contour" is the contour of all triangles around the torso axis, the line
// from the hip-joint centre to the shoulder-joint centre):
//   chest: torso contour at y_a - 3 cm;  waist: smallest torso-contour girth from the hip-joint
//   centre height to y_a - 3 cm;  hips: hull of all non-arm contours at y_b;
//   thigh: plane perpendicular to hip -> knee through its point at height y_c - 3 cm, the non-arm
//   contour around that point;  upper arm: plane perpendicular to shoulder -> elbow through their
//   midpoint, the contour of the arm triangles around it (arm triangles only, so that an arm
//   resting against the torso still gives the arm alone; on MakeHuman and the default model this
//   equals the contour of all triangles);  height: vertical extent of the mesh.
// Bands of planes are the grid heights inside the band plus both of its ends. An open contour
// (a mesh hole in the plane) is closed by the chord between its ends, and counts as one contour;
// the MakeHuman body mesh and the default model are watertight, so none arises there.

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "measure/cross_section.h"
#include "model/body_model.h"

namespace bodies {

struct MeasureOptions {
  double grid_step_m = 0.002;            // plane spacing of scans and bands (DESIGN.md)
  double landmark_tolerance_m = 0.0005;  // bisection stops at this bracket width (DESIGN.md)
  double chest_below_armpit_m = 0.03;    // chest plane at y_a - 3 cm (DESIGN.md)
  double thigh_below_crotch_m = 0.03;    // thigh plane through the bone point at y_c - 3 cm
  double buttock_plateau_m = 0.002;      // reach within 2 mm of the greatest counts as the peak
  // Height bands of the triangle index; ~1 cm keeps a horizontal slice to a few hundred
  // candidate triangles on a 27k-triangle body while a triangle spans one or two bands.
  double index_band_m = 0.01;
  SlicerOptions slicer;

  void Check() const;  // InputError for a non-positive step or tolerance
};

// All lengths in cm. Left/right are the person's sides.
struct Measurements {
  double upper_arm_cm = 0;  // mean of left and right
  double thigh_cm = 0;      // mean of left and right
  double chest_cm = 0;
  double waist_cm = 0;
  double hips_cm = 0;
  double height_cm = 0;

  double upper_arm_left_cm = 0;
  double upper_arm_right_cm = 0;
  double thigh_left_cm = 0;
  double thigh_right_cm = 0;

  // Landmark and site heights above the soles.
  double crotch_height_cm = 0;   // y_c
  double armpit_height_cm = 0;   // y_a
  double buttock_height_cm = 0;  // y_b (the hips plane)
  double waist_height_cm = 0;    // plane of the smallest torso girth
  double chest_height_cm = 0;    // y_a - 3 cm
};

// Measures many shapes of one model: the edge table and arm/non-arm triangle classes are built
// once; Measure() reuses its buffers (so one measurer per thread). The model must outlive it.
class BodyMeasurer {
 public:
  // InputError when the model lacks one of the landmarks the definitions need (naming it).
  explicit BodyMeasurer(const BodyModel& model, const MeasureOptions& options = {});

  // shape: model.num_shapes() weights, or empty for the mean shape. InputError for a wrong size,
  // non-finite geometry, or a landmark that cannot be found (message names it and the model).
  Measurements Measure(const Eigen::VectorXd& shape);

  // 1 for arm triangles (by dominant bone), 0 for the rest; one entry per model triangle.
  const std::vector<std::uint8_t>& arm_triangles() const { return is_arm_; }

 private:
  struct Anchors;
  bool ThighsSeparate(double height, const Anchors& anchors);
  bool SingleContour(double height);
  double TorsoGirth(double height, const Anchors& anchors);
  double BackwardReach(double height);
  double LimbGirth(const Eigen::Vector3d& point, const Eigen::Vector3d& axis,
                   std::span<const int> triangle_ids, const char* site);
  [[noreturn]] void Fail(const std::string& problem) const;

  const BodyModel& model_;
  MeasureOptions options_;
  MeshSlicer slicer_;
  std::vector<std::uint8_t> is_arm_;
  std::vector<int> all_ids_, arm_ids_, non_arm_ids_;
  std::vector<int> landmark_index_;  // model landmark of each entry of kAnchorNames
  std::vector<int> used_vertices_;   // vertices referenced by a triangle
  // Per-shape buffers.
  Eigen::VectorXd vertices_;
  HeightIndex all_index_, non_arm_index_;
  CrossSection section_;
  std::vector<Eigen::Vector2d> hull_scratch_;
};

// One-shot convenience (builds a BodyMeasurer).
Measurements MeasureBody(const BodyModel& model, const Eigen::VectorXd& shape,
                         const MeasureOptions& options = {});

// {"upper_arm", "thigh", "chest", "waist", "hips", "height"} in cm: DESIGN.md's measurements_cm.
nlohmann::json MeasurementsToJson(const Measurements& m);
// {"crotch", "armpit", "buttock", "waist", "chest"}: heights above the soles, cm.
nlohmann::json LandmarkHeightsToJson(const Measurements& m);
// {"upper_arm_left", "upper_arm_right", "thigh_left", "thigh_right"} in cm.
nlohmann::json SideMeasurementsToJson(const Measurements& m);

}  // namespace bodies
