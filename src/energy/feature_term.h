#pragma once

// Feature constraints, Eq. (1): E_features = sum_j c_j ||t_j^pose - x_j||^2 over the tracker
// joints (model.landmarks, posed by Skinner::LandmarkJacobians) against observed 3D features x_j
// with per-joint confidence c_j in [0, 1] (a missing feature contributes nothing).
//
// Residual layout: 3 per landmark, in model.landmarks order: sqrt(c_j) (t_j - x_j), metres, in the
// camera frame; zero rows for missing features. The Jacobian is over the whole pose vector.

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "energy/pose_term.h"

namespace bodies {

struct FeatureTermOptions {
  // w of E_features; each present feature then weighs like 3 w point-to-plane residuals of 1 m.
  // 1.0: during tracking the surface term (thousands of residuals) dominates, as in §4.1; the
  // schedule below raises it for the initial alignment.
  double weight = 1.0;
  void Check() const;
};

// The paper (§4.1) relies on the features for the initial alignment and then lets their weight
// fall towards zero. Weight at outer iteration k (k = 0 is the IK on the features alone):
// initial_weight * decay^k, and 0 from zero_from on.
struct FeatureWeightSchedule {
  double initial_weight = 100.0;  // strong: the features alone place the body at iteration 0
  // Per outer iteration: 100, 10, 1, 0.1. The simulated tracker's joints carry a bias of 2-5 cm
  // each, which 0.25 (100, 25, 6.25, 1.6) left in the final poses: on the 16 MakeHuman turns of
  // scripts/eval_shape.sh the joint error fell from 1.29 to 1.15 cm mean with 0.1, and the
  // upper-arm girth error from +0.45 to +0.37 cm.
  double decay = 0.1;
  int zero_from = 4;  // the paper's tracking ran ~3.5 outer iterations (Table 2)
  double WeightAt(int outer_iteration) const;
  void Check() const;
};

// Observed features, in model.landmarks order (the 15 tracker joints of DESIGN.md); the camera
// frame of landmarks.json, metres.
struct FeatureObservations {
  std::vector<std::optional<Eigen::Vector3d>> positions_in_camera;  // nullopt = missing
  std::vector<double> confidence;                                   // [0, 1]
};

class FeatureTerm final : public PoseTerm {
 public:
  explicit FeatureTerm(const FeatureTermOptions& options = {});

  // Sizes must match the model's landmarks (BODIES_CHECK). A non-finite position, or a confidence
  // that is non-finite or <= 0, counts as missing; confidences above 1 are clamped to 1.
  // camera_from_model: fixed rigid map from the posed model frame to the camera (identity when
  // the pose itself is expressed in the camera frame).
  void SetObservations(const BodyModel& model, const FeatureObservations& observations,
                       const Eigen::Isometry3d& camera_from_model);
  void set_weight(double weight);
  double weight() const { return options_.weight; }
  int num_present() const { return num_present_; }

  std::string_view name() const override { return "features"; }
  bool active() const override { return options_.weight > 0 && num_present_ > 0; }
  double Cost(const Skinner& skinner) override;
  void Linearize(const Skinner& skinner, NormalEquations& equations) override;

 private:
  FeatureTermOptions options_;
  // Targets in the model frame (the rigid camera_from_model is applied once, to the targets,
  // rather than to every posed landmark and Jacobian) and sqrt(c_j) (0 = missing).
  std::vector<Eigen::Vector3d> targets_in_model_;
  std::vector<double> sqrt_confidence_;
  int num_present_ = 0;
  Eigen::VectorXd positions_;
  JacobianMatrix d_pose_;
  Eigen::VectorXd residuals_;
};

}  // namespace bodies
