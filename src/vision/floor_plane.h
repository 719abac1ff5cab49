#pragma once

// The floor as a plane in the camera frame: seeded RANSAC on a strided subset of the points,
// then least-squares refinement (centroid + smallest principal axis) on all inliers.
// Segmentation removes its points; the person's height is measured from it.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "vision/organized_points.h"

namespace bodies {

struct FloorPlaneOptions {
  // Rough up direction in the camera frame: a camera looking roughly horizontally has up ~ -y.
  Eigen::Vector3f up_in_camera{0.0f, -1.0f, 0.0f};
  // Largest angle between the floor normal and up_in_camera (camera tilt or roll).
  float max_tilt_rad = 0.6f;  // about 35 degrees
  // ... of which at most this much about the camera's optical axis (roll: its x component): a
  // camera on a tripod or a shelf is level across, while its pitch varies.
  float max_roll_rad = 0.26f;  // about 15 degrees
  // Camera height above the floor: planes outside this range are not the floor.
  float min_camera_height_m = 0.2f;
  float max_camera_height_m = 3.0f;
  // Inlier band: about twice Kinect v1's axial noise plus a quantization step at 3 m.
  float inlier_distance_m = 0.03f;
  // At most this many hypotheses; fewer once the best one's inlier fraction w makes
  // 1 - (1 - w^3)^k >= ransac_confidence (w = 0.3: 253 draws; w = 0.5: 52).
  int ransac_iterations = 300;
  double ransac_confidence = 0.999;
  // RANSAC scores hypotheses on every sample_stride_px-th pixel in x and y (1/64 of the
  // points: 4,800 at 640x480, plenty to rank planes).
  int sample_stride_px = 8;
  // Least-squares passes on every refine_stride_px-th pixel (1/4: 77k points at 640x480); each
  // re-collects the inliers of the refined plane.
  int refine_iterations = 3;
  int refine_stride_px = 2;
  // A floor needs at least this many inlier pixels (at full resolution).
  int min_inliers = 3000;
  // ... and at most max_below_fraction of the points more than below_floor_m below it (beyond
  // the noise band of a far floor): nothing but reflections and outliers lies under a floor.
  float below_floor_m = 0.15f;
  float max_below_fraction = 0.05f;
  // ... and its inliers span at least this much depth and this share of the image's rows
  // between their 10th and 90th percentiles (a floor recedes from the camera; a plane through a
  // person's forearms lies at one depth, one along the image's bottom edge covers a few rows).
  float min_depth_span_m = 0.3f;
  float min_row_span_fraction = 0.1f;
  std::uint32_t seed = 1;

  void Check() const;  // throws InputError
};

enum class FloorStatus {
  kFound,
  kTooFewPoints,  // fewer valid points than min_inliers: nothing to fit
  kNoFloor,       // no plane within the tilt and height limits has min_inliers inliers
};

struct FloorPlane {
  FloorStatus status = FloorStatus::kNoFloor;
  // Unit normal pointing up (away from the floor, towards the camera side).
  Eigen::Vector3f normal_in_camera = Eigen::Vector3f::Zero();
  // Plane: normal . x + offset = 0. The camera (x = 0) is `offset` metres above the floor.
  float offset = 0.0f;
  int inliers = 0;  // full-resolution points within inlier_distance_m of the final plane

  bool found() const { return status == FloorStatus::kFound; }
  // Signed height of a camera-frame point above the floor (metres).
  float HeightOf(const Eigen::Vector3f& point_in_camera) const {
    return normal_in_camera.dot(point_in_camera) + offset;
  }
};

class FloorPlaneFinder {
 public:
  explicit FloorPlaneFinder(const FloorPlaneOptions& options = {});
  // Deterministic for a given seed. Reuses its sample buffers across frames.
  FloorPlane Find(const OrganizedPoints& points);

 private:
  // Fits normal . x + offset = 0 by least squares to the full-resolution points within
  // inlier_distance_m of `plane`; returns the inlier count.
  int Refine(const OrganizedPoints& points, FloorPlane* plane) const;

  FloorPlaneOptions options_;
  // Strided sample, structure of arrays for the scoring loop.
  std::vector<float> sample_x_;
  std::vector<float> sample_y_;
  std::vector<float> sample_z_;
  std::vector<int> candidates_;  // samples whose local normal is within max_tilt_rad of up
  std::vector<float> inlier_depths_, inlier_rows_;  // the span tests, reused
};

}  // namespace bodies
