#pragma once

// Smoothness energy, Eq. (8): E_smoothness = ||b_t - b_(t-1)||^2, a first-order prior that pulls
// the joint angles towards the previous frame's (zero angular velocity). Optionally the root
// translation (metres) and rotation (radians) are included as well, with the same weight.
//
// Residual layout: sqrt(w) (b_t - b_(t-1)) over pose columns [first, P), first = 0 with the root,
// else 6 (joint angles only); Jacobian the identity on those columns.

#include "energy/pose_term.h"

namespace bodies {

struct SmoothnessTermOptions {
  // w, per rad^2 of change between frames. At 30 fps a limb turning at 1 rad/s moves 0.033 rad per
  // frame, which then costs 1.1e-5, what one 3 mm surface residual costs: it damps jitter without
  // holding back real motion.
  double weight = 1e-2;
  // Also penalise changes of the root translation and rotation.
  bool include_root = false;
  void Check() const;
};

class SmoothnessTerm final : public PoseTerm {
 public:
  explicit SmoothnessTerm(const SmoothnessTermOptions& options = {});

  // The previous frame's pose (model.pose_size() values); until set, the term is inactive.
  void SetPreviousPose(const Eigen::VectorXd& previous_pose);
  void ClearPreviousPose() { has_previous_ = false; }

  std::string_view name() const override { return "smoothness"; }
  bool active() const override { return options_.weight > 0 && has_previous_; }
  double Cost(const Skinner& skinner) override;
  void Linearize(const Skinner& skinner, NormalEquations& equations) override;

 private:
  int FirstColumn() const;

  SmoothnessTermOptions options_;
  Eigen::VectorXd previous_;
  bool has_previous_ = false;
};

}  // namespace bodies
