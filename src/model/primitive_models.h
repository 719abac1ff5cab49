#pragma once

// Small analytic body models: elliptic cylinders skinned to a chain of bones. Tests use them where
// the exact answer is known (perimeters, Jacobians on a tree), and they need no data files.

#include "model/body_model.h"

namespace bodies {

struct CylinderModelOptions {
  double radius_x_m = 0.10;  // semi-axis along model X
  double radius_z_m = 0.10;  // semi-axis along model Z (equal to radius_x_m: a circular cylinder)
  double length_m = 0.90;    // along +Y, from y = 0
  int rings = 31;            // vertex rings along the axis (>= 4)
  int segments = 48;         // vertices per ring (>= 3)
  // Adds a second, thinner cylinder along +X hanging off the middle bone, skinned to a branch
  // bone, so that the skeleton is a tree rather than a chain.
  bool with_branch = false;
};

// Bones: "base" (root, y = 0), "middle" (y = L/3), "top" (y = 2L/3) [, "branch"]; all but the root
// tracked. Skinning weights blend smoothly across each joint. Blendshapes (weights in [0, 1]):
// "radius-incr" (semi-axes x1.5), "length-incr" (length x1.3, joints move with it). Watertight:
// each cylinder is closed by a fan cap at each end. Landmarks: one per bone head, named after it.
BodyModel MakeCylinderModel(const CylinderModelOptions& options = {});

}  // namespace bodies
