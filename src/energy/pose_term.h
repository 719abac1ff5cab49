#pragma once

// One energy term of the tracker's per-frame pose energy (paper §2.2-2.6), in the style of
// htrack's energy classes and small_gicp's factors: a cheap cost-only path for judging trial
// steps and a linearize path that adds w J^T J, w J^T r and the cost into the shared normal
// equations over the full pose vector (layout in model/skinning.h).
//
// Both read the pose (and the fixed shape) from the Skinner, which the caller has posed; a term
// never poses it itself, so several terms share one SetPose per evaluation.

#include <string_view>

#include "model/skinning.h"
#include "solve/normal_equations.h"

namespace bodies {

class PoseTerm {
 public:
  virtual ~PoseTerm() = default;
  virtual std::string_view name() const = 0;
  // False when the term has no data or a zero weight: PoseProblem then skips it (and says so in
  // its per-term costs), rather than each term silently returning nothing.
  virtual bool active() const = 0;
  // Weighted cost at the skinner's pose.
  virtual double Cost(const Skinner& skinner) = 0;
  // Adds the weighted normal equations at the skinner's pose; equations.size() == pose size.
  virtual void Linearize(const Skinner& skinner, NormalEquations& equations) = 0;
};

}  // namespace bodies
