#pragma once

// Simulated full-body scans: a subject standing still on a turntable in front of the simulated
// Kinect v1 (sim/kinect_noise.h), every view's depth back-projected and fused into one point
// cloud in world coordinates, as a KinectFusion-style scanner exports it before meshing (the
// input of `bodies fit-scan`, pipeline/scan_fit.h).
//
// World frame: Y up, the floor at y = 0, the turntable's axis through the origin. The subject
// stands on it with their soles on the floor and faces a seeded heading about Y (a scan does not
// tell the fitter where the person faces). View k of N looks at the axis from the heading
// 2 pi k / N, at the SimulatorOptions camera distance and height (drawn once, stepping back as
// the simulator does for a tall subject). Only the subject is rendered (a scanner crops the
// person); the sensor effects, edge bleeding included, stay in the points.

#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "model/body_model.h"
#include "sim/simulator.h"

namespace bodies {

struct FusedScanOptions {
  // Turntable stops; 8-16 cover a body all round (each surface point is seen within 22.5 degrees
  // of head-on at 8, 11 at 16).
  int views = 12;
  // The subject's heading about Y is drawn uniformly from [0, 2 pi) when true, else 0 (facing +Z).
  bool random_heading = true;
  // What fusion keeps of each view, as fusion software does (KinectFusion weighs a measurement
  // by its incidence and distrusts depth edges): pixels seen at an incidence below
  // max_incidence_rad (pi / 2: all), none within edge_margin_px of a depth edge or a hole (< 0:
  // the sensor model's max_bleed_px, 2 px of edge bleeding; 0: none). The incidence is the
  // rendered surface's (a scanner estimates it from its depth). Raw concatenation of every pixel
  // puts the noise's tangential part outside every curved surface (about sigma^2 / 2R: 1.6 mm on
  // a 3.7 cm upper arm at sigma = 11 mm, 2.7 m away); 70 degrees was chosen on the tuning
  // subjects of docs/2026-12-20-scans.md (60, the sensor model's axial_angle_from_rad, also
  // loses the crown and the shoulders' tops, seen only from above 60 degrees).
  double max_incidence_rad = 70.0 * std::numbers::pi / 180;
  int edge_margin_px = -1;
  void Check() const;  // InputError for fewer than 1 or more than 360 views
};

struct FusedScan {
  std::vector<Eigen::Vector3d> points;  // world frame, metres
  nlohmann::json truth;                 // bodies-gt/1: the subject, measurements, one frame
  BodyModel subject_model;              // the model with the subject's displacement
  Eigen::VectorXd shape;                // the subject's weights
  Eigen::VectorXd rest_vertices;        // the subject's rest mesh, 3V
};

// The subject of `options` (seed, subject_seed, subject, noise, kinect, camera placement) in the
// first pose of options.motion. Deterministic in the seeds.
FusedScan MakeFusedScan(const BodyModel& model, const std::string& model_spec,
                        const SimulatorOptions& options, const FusedScanOptions& scan);

// Writes folder/scan.ply (binary PLY, x y z) and the truth, folder/gt/gt.json and
// folder/gt/body_rest.obj, through a staging folder (an existing folder is replaced only when it
// holds a previous scan.ply): `bodies eval RESULT folder` then compares a fit with the truth.
void WriteFusedScan(const FusedScan& scan, const std::string& folder);

}  // namespace bodies
