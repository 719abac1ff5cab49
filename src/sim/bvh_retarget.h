#pragma once

// Retargeting a BVH clip onto a BodyModel's skeleton.
//
// Joints are mapped by name (BvhBoneNameTable: CMU "Daz-friendly" and Bandai names to the
// MakeHuman game_engine names). Rest poses differ (the CMU zero pose is a T-pose, the Bandai zero
// pose is neither, ours is an A-pose), so rotations are transferred through bone directions:
// for a mapped bone with BVH world rotation G(t) and G_ref in the BVH's zero pose, the rotation
// that takes the BVH bone from its reference to frame t is D(t) = G(t) G_ref^T. With C the
// smallest rotation taking our rest bone direction onto the BVH reference direction, our bone's
// world rotation is M = D(t) C, which turns our rest direction exactly onto the BVH's animated
// direction; the local Euler angles follow from M_parent (skinning.h). The root rotation is
// D_hips(t) F_ref, F_ref being the BVH body frame (left, up, forward) in the reference pose, so
// that the body faces where the clip's body faces. The root translation is the BVH hip
// trajectory scaled by the ratio of leg lengths (which also converts units), resampled to the
// requested fps with quaternion interpolation of the joint rotations.

#include <string>
#include <utility>
#include <vector>

#include "io/bvh_reader.h"
#include "model/body_model.h"
#include "sim/motion.h"

namespace bodies {

struct BvhRetargetOptions {
  // First clip frame used: 1 skips the synthetic T-pose that the CMU conversion puts in frame 0.
  int start_frame = 1;
  // From start_frame on, frames are skipped while some joint turns faster than this (radians per
  // second) towards the next frame: the CMU converter blends its T-pose into the captured pose
  // over the next 4 frames at 120 Hz (12_02: the shoulders turn 90 degrees in 33 ms, 47 rad/s,
  // and at 30 fps the hands move 50 cm in one frame), which no person does. Captured walks turn
  // at most 2-4 rad/s. The skip stops at the first slower frame, so fast motion later in a clip
  // is kept. 0 = nothing skipped.
  double max_lead_in_rate_rad_s = 10.0;
  // Drop the horizontal root travel: a simulated camera is fixed, and the clips walk 5-10 m.
  bool in_place = true;

  void Check() const;  // InputError for a negative start_frame or lead-in rate
};

// (BVH joint name, game_engine bone name) pairs for the two staged skeletons.
const std::vector<std::pair<std::string, std::string>>& BvhBoneNameTable();

// The clip frame that RetargetBvh starts at: options.start_frame, moved past the lead-in
// (max_lead_in_rate_rad_s). InputError (naming the clip) when start_frame is outside the clip.
int FirstRetargetedFrame(const BvhClip& clip, const BvhRetargetOptions& options);

// `frames` poses at `fps` for `model`, from FirstRetargetedFrame on. When the sequence is longer
// than the clip, the last clip frame is held (the motion stops) rather than jumping back to the
// start. InputError (naming the clip) when the clip maps fewer than the hips and both legs, or when
// start_frame is outside the clip.
Motion RetargetBvh(const BvhClip& clip, const BodyModel& model, int frames, double fps,
                   const BvhRetargetOptions& options = {});

}  // namespace bodies
