#pragma once

// A clothing-like loose layer over a simulated subject (DESIGN.md "Real recordings": loose
// clothing). The layer is a displacement of the rest mesh along its normals, so it is skinned
// with the body and moves with it: each vertex moves out by a smooth, seeded amount in
// [min_offset_m, max_offset_m] times its loose weight, the sum of its skinning weights on the
// trunk and thigh bones (pelvis, spine, clavicles, thighs: a shirt and loose trousers), so that
// the layer fades to ~0 over the neck, elbows and knees and is 0 on the head, forearms, hands,
// calves and feet.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "model/body_model.h"

namespace bodies {

struct ClothingOptions {
  double min_offset_m = 0.01;  // the layer lies 1-4 cm outside the skin where it is fully loose
  double max_offset_m = 0.04;
  // The offset varies as the mean of `waves` plane waves of this wavelength in seeded directions
  // and phases (folds a few tens of cm apart, not per-vertex noise).
  double wavelength_m = 0.5;
  int waves = 3;

  void Check() const;  // InputError unless 0 <= min <= max, wavelength > 0, waves >= 1
};

// Each vertex's loose weight in [0, 1] (see above); the bone names are those of MakeHuman's
// game_engine rig, which the embedded default model shares, plus the default rig's "upperleg".
std::vector<double> LooseLayerWeights(const BodyModel& model);

// The layer's displacement (3V) of the rest mesh at `shape` (empty = mean shape); from `seed`
// alone. Fold it into a copy of the model's vertex_mean to pose the layer's outer surface.
Eigen::VectorXd LooseLayerDisplacement(const BodyModel& model, const Eigen::VectorXd& shape,
                                       const ClothingOptions& options, std::uint64_t seed);

}  // namespace bodies
