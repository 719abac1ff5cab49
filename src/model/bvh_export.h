#pragma once

// BVH (Biovision hierarchy) writer for a tracked motion (DESIGN.md: `motion.bvh`).
//
// The hierarchy holds the root and the tracked bones; an untracked bone between two tracked ones
// keeps its rest orientation relative to its parent (skinning.h), so it is folded into its tracked
// child's OFFSET without changing any joint position. Joint frames are axis-aligned with the
// model frame at rest (the BVH habit), so OFFSETs are plain model-frame differences of the shaped
// rest joints, in units of 1 / BvhOptions::units_per_metre metres (centimetres by default).
//
// Channels (angles in degrees):
//  - root: Xposition Yposition Zposition Yrotation Xrotation Zrotation: its posed head
//    t_root + translation (OFFSET 0 0 0, so readers that add the OFFSET and readers that do not
//    agree), then the pose's YXZ Euler angles, which are already about model axes;
//  - bone j: Xrotation Yrotation Zrotation: its rotation relative to its BVH parent expressed in
//    the parent's axis-aligned frame, M_parent^T M_j = R_rest_j E_xyz(beta_j) R_rest_j^T
//    (skinning.h), re-decomposed as XYZ Euler angles (each channel unwrapped to the multiple of
//    360 degrees nearest the previous frame, so players interpolate the short way).
// A bone without tracked descendants ends in an End Site at its mean-shape tail.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/body_model.h"

namespace bodies {

struct BvhOptions {
  // BVH length unit: 100 = centimetres, the unit of CMU-style BVH files and most BVH tools
  // (Blender's importer then needs a 0.01 scale); 1 = metres.
  double units_per_metre = 100.0;
};

// shape: S weights or empty (mean shape); poses: pose vectors (layout in skinning.h), one MOTION
// line each; fps > 0 (Frame Time = 1 / fps). Throws InputError naming `path` for wrong sizes,
// non-finite values, fps <= 0 or an unwritable path.
void WriteBvh(const std::string& path, const BodyModel& model, const Eigen::VectorXd& shape,
              const std::vector<Eigen::VectorXd>& poses, double fps,
              const BvhOptions& options = {});

}  // namespace bodies
