#include "sim/bvh_retarget.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "io/bvh_reader.h"
#include "model/makehuman.h"
#include "model/skinning.h"
#include "sim/motion_test_model.h"
#include "testing/shared_data.h"

namespace bodies {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return kRadToDeg * std::atan2(a.cross(b).norm(), a.dot(b));
}

// (our bone, our child bone, BVH joint, BVH child joint) segments whose directions must agree.
struct Segment {
  const char* bone;
  const char* child;
  const char* bvh;
  const char* bvh_child;
};

// Retargets `frames` frames of the clip at a rate that divides the clip's, so that every output
// frame lands on a clip frame, and compares segment directions in the world (both Y up).
void ExpectDirectionsMatch(const std::string& path, const BodyModel& model, double fps,
                           const std::vector<Segment>& segments, double* max_error_deg) {
  const BvhClip clip = ReadBvh(path);
  const int frames = 12;
  BvhRetargetOptions options;
  const Motion motion = RetargetBvh(clip, model, frames, fps, options);
  ASSERT_EQ(motion.num_frames(), frames);
  const int step = static_cast<int>(std::lround(clip.fps() / fps));
  const int first = FirstRetargetedFrame(clip, options);
  Skinner skinner(model);
  std::vector<Eigen::Matrix3d> rotations;
  std::vector<Eigen::Vector3d> positions;
  *max_error_deg = 0;
  for (int i = 0; i < frames; ++i) {
    skinner.SetPose(motion.poses[i]);
    clip.WorldPose(first + step * i, rotations, positions);
    for (const Segment& s : segments) {
      const Eigen::Vector3d ours = skinner.joint_position(model.skeleton.Find(s.child)) -
                                   skinner.joint_position(model.skeleton.Find(s.bone));
      const Eigen::Vector3d theirs =
          positions[clip.Find(s.bvh_child)] - positions[clip.Find(s.bvh)];
      const double error = AngleDeg(ours, theirs);
      *max_error_deg = std::max(*max_error_deg, error);
      EXPECT_LT(error, 2.0) << path << " frame " << i << " " << s.bone;
    }
  }
}

TEST(BvhRetarget, CmuWalkLimbDirectionsMatchTheClip) {
  BODIES_REQUIRE_SHARED(clip, "mocap/cmu/02_01.bvh");
  double max_error = 0;
  ExpectDirectionsMatch(clip, testing::MakeStickFigureModel(), 30.0,
                        {{"upperarm_l", "lowerarm_l", "lShldr", "lForeArm"},
                         {"lowerarm_r", "hand_r", "rForeArm", "rHand"},
                         {"thigh_l", "calf_l", "lThigh", "lShin"},
                         {"calf_r", "foot_r", "rShin", "rFoot"},
                         {"spine_01", "spine_03", "abdomen", "chest"}},
                        &max_error);
  EXPECT_LT(max_error, 0.01);  // exact up to rounding: M = D(t) C aligns each segment
}

TEST(BvhRetarget, BandaiArmRaiseDirectionsMatchTheClip) {
  BODIES_REQUIRE_SHARED(clip, "mocap/bandai/dataset-2_raise-up-both-hands_normal_070.bvh");
  double max_error = 0;
  ExpectDirectionsMatch(clip, testing::MakeStickFigureModel(), 15.0,
                        {{"upperarm_l", "lowerarm_l", "UpperArm_L", "LowerArm_L"},
                         {"upperarm_r", "lowerarm_r", "UpperArm_R", "LowerArm_R"},
                         {"lowerarm_l", "hand_l", "LowerArm_L", "Hand_L"},
                         {"thigh_r", "calf_r", "UpperLeg_R", "LowerLeg_R"}},
                        &max_error);
  EXPECT_LT(max_error, 0.01);
}

// MakeHuman's game_engine rig: pelvis is the root bone, the spine has three bones, rolls differ.
TEST(BvhRetarget, MakeHumanRigFollowsTheCmuWalk) {
  BODIES_REQUIRE_SHARED(clip, "mocap/cmu/02_01.bvh");
  BODIES_REQUIRE_SHARED(makehuman, "makehuman");
  double max_error = 0;
  ExpectDirectionsMatch(clip, LoadMakeHumanModel(makehuman), 30.0,
                        {{"upperarm_l", "lowerarm_l", "lShldr", "lForeArm"},
                         {"lowerarm_r", "hand_r", "rForeArm", "rHand"},
                         {"thigh_l", "calf_l", "lThigh", "lShin"},
                         {"calf_r", "foot_r", "rShin", "rFoot"}},
                        &max_error);
  EXPECT_LT(max_error, 0.01);
}

TEST(BvhRetarget, CmuClipKeepsFacingAndScalesTheTrajectory) {
  BODIES_REQUIRE_SHARED(path, "mocap/cmu/02_01.bvh");
  const BvhClip clip = ReadBvh(path);
  const BodyModel model = testing::MakeStickFigureModel();
  BvhRetargetOptions options;
  options.in_place = false;
  const int frames = 60;
  const Motion motion = RetargetBvh(clip, model, frames, 30.0, options);
  Skinner skinner(model);
  const int pelvis = model.skeleton.Find("pelvis");
  skinner.SetPose(motion.poses.front());
  const Eigen::Vector3d start = skinner.joint_position(pelvis);
  skinner.SetPose(motion.poses.back());
  const Eigen::Vector3d end = skinner.joint_position(pelvis);
  std::vector<Eigen::Matrix3d> rotations;
  std::vector<Eigen::Vector3d> positions;
  const int first = FirstRetargetedFrame(clip, options);
  clip.WorldPose(first, rotations, positions);
  const Eigen::Vector3d clip_start = positions[clip.Find("hip")];
  clip.WorldPose(first + 4 * (frames - 1), rotations, positions);
  const Eigen::Vector3d clip_end = positions[clip.Find("hip")];
  // Our legs: 0.43 + 0.42 m; the clip's: 36.8 + 45.1 cm (README): the trajectory scales by that.
  const Eigen::Vector3d travel = end - start;
  const Eigen::Vector3d clip_travel = clip_end - clip_start;
  EXPECT_GT(clip_travel.norm(), 20.0);  // the clip walks (cm)
  EXPECT_NEAR(travel.x() / clip_travel.x(), travel.z() / clip_travel.z(), 1e-6);
  EXPECT_NEAR(travel.z() / clip_travel.z(), 0.85 / 81.9, 0.001);
  // In place (the default), the pelvis only moves vertically.
  const Motion in_place = RetargetBvh(clip, model, frames, 30.0);
  skinner.SetPose(in_place.poses.back());
  const Eigen::Vector3d still =
      skinner.joint_position(pelvis) - model.joint_mean.segment<3>(3 * pelvis);
  EXPECT_NEAR(still.x(), 0.0, 1e-9);
  EXPECT_NEAR(still.z(), 0.0, 1e-9);
  EXPECT_LT(std::abs(still.y()), 0.1);
}

TEST(BvhRetarget, RejectsClipsWithoutMappableLegs) {
  BvhClip clip;
  clip.source = "arm.bvh";
  clip.joints.resize(1);
  clip.joints[0].name = "hip";
  clip.frame_time_s = 0.01;
  clip.motion.setZero(3, 0);
  const BodyModel model = testing::MakeStickFigureModel();
  try {
    RetargetBvh(clip, model, 5, 30.0);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("arm.bvh: no joint maps onto the model's 'thigh_l' bone"),
              std::string::npos)
        << e.what();
  }
}

// One joint whose X rotation ramps by 0.4 rad per frame at 120 Hz (48 rad/s) from frame 0 to 3,
// as the CMU converter blends out of its T-pose, then creeps on, then jumps at frame 6.
BvhClip LeadInClip() {
  BvhClip clip;
  clip.source = "ramp.bvh";
  clip.joints.resize(1);
  clip.joints[0].name = "hip";
  clip.joints[0].channels = {BvhChannel::kXrotation, BvhChannel::kYrotation,
                             BvhChannel::kZrotation};
  clip.num_channels = 3;
  clip.frame_time_s = 1.0 / 120.0;
  const double angles[] = {0.0, 0.4, 0.8, 1.2, 1.21, 1.22, 2.0, 2.01};
  clip.motion.setZero(8, 3);
  for (int f = 0; f < 8; ++f) clip.motion(f, 0) = angles[f];
  return clip;
}

TEST(BvhRetarget, TheLeadInFromTheTPoseIsSkipped) {
  const BvhClip clip = LeadInClip();
  BvhRetargetOptions options;
  EXPECT_EQ(FirstRetargetedFrame(clip, options), 3);  // the ramp's end; the later jump stays
  options.max_lead_in_rate_rad_s = 50.0;              // faster than the ramp: nothing skipped
  EXPECT_EQ(FirstRetargetedFrame(clip, options), 1);
  options.max_lead_in_rate_rad_s = 0.0;
  EXPECT_EQ(FirstRetargetedFrame(clip, options), 1);
  options.max_lead_in_rate_rad_s = 10.0;
  options.start_frame = 4;
  EXPECT_EQ(FirstRetargetedFrame(clip, options), 4);
  options.start_frame = 8;
  EXPECT_THROW(FirstRetargetedFrame(clip, options), InputError);
  options.start_frame = 1;
  options.max_lead_in_rate_rad_s = -1.0;
  EXPECT_THROW(FirstRetargetedFrame(clip, options), InputError);
}

// The CMU clips turn the arms down from the T-pose in their frames 1-4: retargeted at 30 fps, the
// hands moved 50 cm between the first two frames of 12_02. Past the lead-in they move as a walk
// (its fastest joint: 7 cm per frame).
TEST(BvhRetarget, ACmuClipStartsPastTheConvertersBlend) {
  BODIES_REQUIRE_SHARED(path, "mocap/cmu/12_02.bvh");
  const BvhClip clip = ReadBvh(path);
  EXPECT_EQ(FirstRetargetedFrame(clip, {}), 5);
  const BodyModel model = testing::MakeStickFigureModel();
  const int hand = model.skeleton.Find("hand_l");
  const auto first_step_m = [&](const BvhRetargetOptions& options) {
    const Motion motion = RetargetBvh(clip, model, 2, 30.0, options);
    Skinner skinner(model);
    skinner.SetPose(motion.poses[0]);
    const Eigen::Vector3d start = skinner.joint_position(hand);
    skinner.SetPose(motion.poses[1]);
    return (skinner.joint_position(hand) - start).norm();
  };
  BvhRetargetOptions blended;
  blended.max_lead_in_rate_rad_s = 0.0;
  EXPECT_GT(first_step_m(blended), 0.3);
  EXPECT_LT(first_step_m({}), 0.1);  // a walking hand: 6 cm
}

}  // namespace
}  // namespace bodies
