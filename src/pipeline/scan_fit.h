#pragma once

// Pose and shape from ONE full-body 3D scan (`bodies fit-scan`): a point cloud or a mesh of any
// topology, in metres, from a KinectFusion-style fusion, a structured-light booth or
// photogrammetry. The surface term alone (Eq. 2, energy/surface_term.h) does all the work, with
// correspondences found by nearest neighbours in 3D in both directions instead of by projection
// (a scan has no single camera):
//   model -> scan: each sampled posed vertex and the nearest scan point;
//   scan -> model: each sampled scan point and the nearest posed vertex (this pulls the model
//   out to data it does not reach yet, which model -> scan alone never sees);
// both kept within a distance gate that shrinks over the rounds and where the normals agree
// (unsigned: a point cloud's normals have no known side); each scan point weighs the raw points
// its voxel averaged (so averaging only compresses). Each round solves the pose with the
// tracker's problem (energy/pose_problem.h, the surface and neutral prior terms) and then the
// shape with the Modeler (pipeline/modeler.h: the same correspondences, pose eliminated, L1).
//
// Frames: the scan is first rotated so that its up axis is +Y (the model's), the skinner then
// poses the model directly in that frame (camera_from_model = identity, as in the tracker).
// Every hypothesis starts at the shape whose body matches the mean body scaled to the scan's
// stature (so joints start near their heights). The heading about the vertical is unknown:
// `headings` hypotheses evenly spaced in yaw are each fitted for a few rounds with fewer
// correspondences, and the one with the lowest truncated distance score goes on from where it
// ended, at the final gate. The choices and their measurements: docs/2026-12-20-scans.md.

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "energy/pose_problem.h"
#include "model/body_model.h"
#include "pipeline/modeler.h"

namespace bodies {

// A scan as read from disk: points, and triangles or normals when the file has them.
struct Scan {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3i> triangles;  // may be empty (a point cloud)
  std::vector<Eigen::Vector3d> normals;    // empty or one per point
};

// .ply (io/ply.h), .obj (model/obj_reader.h) or .pcd (io/pcd.h; NaN points dropped), by the
// extension (case-insensitive). InputError naming the file for another extension, a file the
// reader refuses, or fewer than 100 points.
Scan ReadScan(const std::string& path);

// The rotation that takes `axis` ("x", "y", "z", "-x", "-y", "-z", case-insensitive) to +Y, as
// a proper rotation. InputError naming "--up" for anything else.
Eigen::Matrix3d UpFromAxis(const std::string& axis);

struct ScanFitOptions {
  // Scan points are averaged in cubes of this size first: a fused scan holds every view's noisy
  // copy of the surface (300k points), 1 cm keeps one point per cm^2 of skin, far finer than
  // the girths' 4-9 mm tolerances need from the mean of a patch.
  double voxel_m = 0.01;
  // Normals of a point cloud: the plane fitted (PCA) to the points within this radius; points
  // with fewer than min_neighbours there are dropped as stray (edge bleeding, outliers).
  double normal_radius_m = 0.03;
  int min_neighbours = 6;
  // Yaw hypotheses, evenly spaced; each gets heading_rounds rounds before the best goes on.
  int headings = 12;
  int heading_rounds = 5;
  // Rounds of pose + shape for the chosen heading.
  int rounds = 10;
  // Correspondences sampled per direction and round (evenly strided), while choosing the
  // heading and then.
  int heading_correspondences = 1500;
  int max_correspondences = 6000;

  // The distance gate, shrinking geometrically from gate_start_m to gate_end_m over a
  // hypothesis's rounds, then from refine_gate_start_m to gate_end_m over the chosen one's: 12 cm
  // covers a stature-scaled start against a wide subject (0.2 m let a
  // forearm settle on the hip); 3 cm is about three times the Kinect v1's axial noise at 2.5 m
  // (9.6 mm, DESIGN.md's sensor model).
  double gate_start_m = 0.12;
  double gate_end_m = 0.03;
  // 6 cm lets a limb a few cm off at the end of its hypothesis come back (tuning subjects: mean
  // joint error 0.70 -> 0.56 cm against a gate held at 3 cm, girths within 0.05 cm).
  double refine_gate_start_m = 0.06;
  // |cos| of the angle between a scan normal and the vertex normal, at least.
  double min_normal_agreement = 0.5;
  // The shape is not solved in the first rounds of each hypothesis (the pose first gets the
  // limbs into their places at the start shape).
  int pose_only_rounds = 2;
  // Pose: the tracker's problem and Levenberg-Marquardt iterations per round.
  PoseProblemOptions pose;
  int pose_iterations = 10;
  // Shape: the fit's Modeler (FitSettings::modeler: gamma3 3e-4, L1).
  ModelerOptions modeler;

  ScanFitOptions();
  void Check() const;  // InputError naming "ScanFitOptions" for a value out of range
};

struct ScanFitResult {
  Eigen::VectorXd pose;                   // in the up-oriented scan frame (model.pose_size())
  Eigen::VectorXd shape;                  // model.num_shapes()
  double heading_rad = 0;                 // the chosen yaw hypothesis (before refinement)
  std::vector<double> heading_scores_m2;  // per hypothesis, lower is better
  double score_m2 = 0;                    // the final truncated mean squared distance
  double rms_m = 0;                       // point-to-plane RMS of the final correspondences
  int correspondences = 0;                // of the final round, both directions
  // Share of the sampled scan points with a fitted vertex within gate_end_m whose normal agrees:
  // how much of the scan the body explains (fit-scan's quality verdict).
  double explained = 0;
  int points_read = 0;
  int points_used = 0;  // after voxel averaging and stray removal
  double prepare_ms = 0, headings_ms = 0, refine_ms = 0, total_ms = 0;
};

// Fits `model` to `scan_in_up` (already rotated so that up is +Y). `progress(done, total)` after
// each round. InputError naming `source` when fewer than 100 points are left after averaging.
ScanFitResult FitScan(const BodyModel& model, const Scan& scan_in_up, const ScanFitOptions& options,
                      const std::string& source,
                      const std::function<void(int, int)>& progress = {});

}  // namespace bodies
