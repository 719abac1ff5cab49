#pragma once

// Smoothness energy, Eq. (8): E_smoothness = ||b_t - b_(t-1)||^2, a first-order prior that pulls
// the joint angles towards the previous frame's (zero angular velocity). Optionally the root
// translation (metres) and rotation (radians) are included as well, with the same weight.
//
// Residual layout: sqrt(w s_c) (b_t - b_(t-1)) over pose columns c in [first, P), first = 0 with
// the root, else 6 (joint angles only); Jacobian diagonal on those columns. s_c, a per-column
// multiplier, is 1 unless set (SetColumnScale: the tracker holds a limb no data sees harder).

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
  // Multipliers s_c of the weight per pose column (pose_size() values, each >= 0) until cleared.
  void SetColumnScale(const Eigen::VectorXd& scale);
  void ClearColumnScale() { has_scale_ = false; }

  std::string_view name() const override { return "smoothness"; }
  bool active() const override { return options_.weight > 0 && has_previous_; }
  double Cost(const Skinner& skinner) override;
  void Linearize(const Skinner& skinner, NormalEquations& equations) override;

 private:
  int FirstColumn() const;

  SmoothnessTermOptions options_;
  Eigen::VectorXd previous_;
  Eigen::VectorXd scale_;
  bool has_previous_ = false;
  bool has_scale_ = false;
};

}  // namespace bodies
