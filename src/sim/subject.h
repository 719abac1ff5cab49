#pragma once

// Simulated subjects: who stands in front of the simulated camera. A subject is a shape (weights
// of the model's blendshapes) plus, optionally, a smooth displacement that no blendshape spans, so
// that the truth of a synthetic sequence need not lie in the span of the fitter's basis.

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "model/body_model.h"

namespace bodies {

struct SubjectOptions {
  std::string kind = "random";  // "random" (seeded) or "mean" (all weights 0)
  // random: each exclusive group of blendshapes (X-min/X-max, *-decr/*-incr, gender-*, race-*)
  // is active with this probability; the active member gets a weight uniform in [0, max_weight].
  double active_probability = 0.6;
  double max_weight = 0.7;
  // Non-blendshape displacement: a sum of Gaussian bumps along the rest normals. 0 = none.
  int bumps = 0;
  double bump_amplitude_m = 0.006;  // peak |displacement| of one bump (6 mm)
  double bump_radius_m = 0.12;      // Gaussian sigma over rest-pose distance
  void Check() const;               // InputError for an unknown kind or out-of-range values
};

struct Subject {
  Eigen::VectorXd shape;         // model.num_shapes() weights in [0, 1]
  Eigen::VectorXd displacement;  // 3V, added to the rest mesh (zero when bumps = 0)
};

Subject MakeSubject(const BodyModel& model, const SubjectOptions& options, std::uint64_t seed);

// The model with `subject.displacement` folded into its mean mesh (joints unchanged): posing it
// with subject.shape gives the subject's body.
BodyModel ModelOfSubject(const BodyModel& model, const Subject& subject);

// The name of the group a blendshape belongs to for exclusive sampling: "measure-waist-circ" for
// "measure-waist-circ-incr", "weight" for "weight-max", "gender" for "gender-male", ...
std::string BlendshapeGroup(const std::string& name);

}  // namespace bodies
