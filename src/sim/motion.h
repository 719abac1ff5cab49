#pragma once

// Motions: per-frame pose vectors for a BodyModel (layout in model/skinning.h), procedural
// (`turn`, `walk`, `arms`, the scanning poses `tpose`, `apose`, `psi`) or retargeted from a BVH
// clip (sim/bvh_retarget.h).
//
// Procedural motions find bones by the MakeHuman game_engine names (pelvis, spine_01..03,
// neck_01, head, clavicle_l, upperarm_l, lowerarm_l, hand_l, thigh_l, calf_l, foot_l, and _r),
// which the MakeHuman and embedded models share; bones a model lacks or does not track are left
// at rest. Limb rotations are designed about anatomical axes in the model frame (Y up, the body
// faces +Z, +X is the person's left) and converted to the bone's Euler angles through its rest
// frame: for a rotation A relative to the parent, E_xyz(beta) = R_rest^T A R_rest (skinning.h:
// M_j = M_parent R_rest E R_rest^T = M_parent A).

#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/body_model.h"

namespace bodies {

struct Motion {
  double fps = 30.0;
  std::vector<Eigen::VectorXd> poses;  // one per frame, model.pose_size() each

  int num_frames() const { return static_cast<int>(poses.size()); }
};

struct ProceduralMotionOptions {
  // turn: the scanning motion of the paper's Fig. 9, a full turn in place with the arms going up
  // and down sideways.
  int turn_arm_cycles = 3;               // arm raises during the whole turn
  double turn_arm_elevation_rad = 0.35;  // highest arm elevation above horizontal (20 deg)
  // The body's yaw at the first frame and its turn over the sequence (a part of the turn, such
  // as the side views alone, for a short test sequence).
  double turn_start_rad = 0.0;
  double turn_rad = 2 * std::numbers::pi;
  // walk: walking in place (treadmill-like), legs and arms swinging in opposition.
  double walk_stride_hz = 0.9;       // full gait cycles per second (a slow walk)
  double walk_hip_swing_rad = 0.42;  // thigh swing amplitude, forward and back (24 deg)
  double walk_knee_bend_rad = 0.9;   // peak knee flexion in the swing phase (52 deg)
  double walk_arm_swing_rad = 0.3;   // upper-arm swing amplitude (17 deg)
  double walk_elbow_bend_rad = 0.3;  // constant elbow flexion while walking
  double walk_bob_m = 0.02;          // pelvis drop at mid-stride
  // arms: standing; the left then the right arm rises sideways above the head and waves.
  double arms_cycle_s = 4.0;         // one arm's raise, wave and lowering
  double arms_elevation_rad = 1.05;  // upper arm above horizontal at the top (60 deg)
  double arms_elbow_bend_rad = 0.8;  // forearm bend towards the head at the top
  double arms_wave_rad = 0.35;       // forearm wave amplitude about the bend
  double arms_wave_hz = 2.0;         // waves per second
  // tpose, apose, psi: a scanning pose (DESIGN.md "Real recordings") held while the body turns
  // in place as in `turn` (turn_start_rad, turn_rad), with a small natural sway. T: arms
  // horizontal; A: arms apose_arm_elevation_rad; Psi: upper arms psi_upper_arm_elevation_rad,
  // forearms vertical (wrists above the head, fingertips ~2.1 m high on a 1.8 m person).
  double apose_arm_elevation_rad = -std::numbers::pi / 4;  // 45 degrees down
  double psi_upper_arm_elevation_rad = 0.7;                // 40 degrees up
  // Sway: the body leans about its soles (pitch and roll) and the arms drift, each by up to
  // sway_rad (0.01 rad moves a 1.8 m person's head by ~1.8 cm) at about sway_hz.
  double sway_rad = 0.01;
  double sway_hz = 0.2;

  void Check() const;  // InputError on a non-positive rate or cycle count
};

// Builds the per-frame motions; `frames` >= 1 and `fps` > 0 (InputError otherwise).
Motion MakeTurnMotion(const BodyModel& model, int frames, double fps,
                      const ProceduralMotionOptions& options = {});
Motion MakeWalkMotion(const BodyModel& model, int frames, double fps,
                      const ProceduralMotionOptions& options = {});
Motion MakeArmsMotion(const BodyModel& model, int frames, double fps,
                      const ProceduralMotionOptions& options = {});
enum class ScanPose { kT, kA, kPsi };
Motion MakeScanPoseMotion(const BodyModel& model, ScanPose scan_pose, int frames, double fps,
                          const ProceduralMotionOptions& options = {});

// The simulator's --motion: "turn", "walk", "arms", "tpose", "apose", "psi" or "bvh:FILE" (a clip
// retargeted with RetargetBvh and default options). InputError for an unknown name or an unreadable
// clip.
Motion MotionFromSpec(const std::string& spec, const BodyModel& model, int frames, double fps,
                      const ProceduralMotionOptions& options = {});

// --- helpers shared with bvh_retarget ---

// First pose column of the bone's three Euler angles, or -1 when it is the root or untracked.
int PoseColumn(const BodyModel& model, int bone);

// The bone's rest direction (head to tail, +Y of its rest frame) in model axes.
Eigen::Vector3d RestBoneDirection(const BodyModel& model, int bone);

// Euler XYZ angles of `bone` that make its posed rotation M_parent * relative (relative in model
// axes): MatrixToEuler(R_rest^T relative R_rest).
Eigen::Vector3d EulerForRelativeRotation(const BodyModel& model, int bone,
                                         const Eigen::Matrix3d& relative);

// Rotation by `angle` about the axis direction x toward, so that a positive angle turns
// `direction` toward `toward` (both model axes). Identity when they are parallel.
Eigen::Matrix3d SwingToward(const Eigen::Vector3d& direction, const Eigen::Vector3d& toward,
                            double angle);

}  // namespace bodies
