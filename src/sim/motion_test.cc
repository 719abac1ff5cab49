#include "sim/motion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "model/default_model.h"
#include "model/primitive_models.h"
#include "model/skinning.h"
#include "sim/motion_test_model.h"

namespace bodies {
namespace {

constexpr double kFps = 30.0;

// The 15 tracker landmarks of every frame of `motion`.
std::vector<Eigen::VectorXd> Landmarks(const BodyModel& model, const Motion& motion) {
  Skinner skinner(model);
  std::vector<Eigen::VectorXd> out;
  for (const auto& pose : motion.poses) {
    skinner.SetPose(pose);
    Eigen::VectorXd positions;
    skinner.LandmarkJacobians(positions, nullptr, nullptr);
    out.push_back(positions);
  }
  return out;
}

Eigen::Vector3d Joint(const BodyModel& model, const Eigen::VectorXd& landmarks, const char* name) {
  return landmarks.segment<3>(3 * model.FindLandmark(name));
}

// Horizontal distance of a point from the vertical line through the torso landmark.
double DistanceFromTorsoAxis(const BodyModel& model, const Eigen::VectorXd& landmarks,
                             const char* name) {
  const Eigen::Vector3d d = Joint(model, landmarks, name) - Joint(model, landmarks, "torso");
  return std::hypot(d.x(), d.z());
}

int CountPeaks(const std::vector<double>& values, double threshold) {
  int peaks = 0;
  for (std::size_t i = 1; i + 1 < values.size(); ++i) {
    if (values[i] > threshold && values[i] >= values[i - 1] && values[i] > values[i + 1]) ++peaks;
  }
  return peaks;
}

double Correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const Eigen::Map<const Eigen::VectorXd> x(a.data(), static_cast<Eigen::Index>(a.size()));
  const Eigen::Map<const Eigen::VectorXd> y(b.data(), static_cast<Eigen::Index>(b.size()));
  const Eigen::VectorXd dx = x.array() - x.mean();
  const Eigen::VectorXd dy = y.array() - y.mean();
  return dx.dot(dy) / (dx.norm() * dy.norm());
}

TEST(Motion, RelativeRotationBecomesTheBonesModelRotation) {
  const BodyModel model = testing::MakeStickFigureModel();
  const int bone = model.skeleton.Find("lowerarm_l");
  const Eigen::Matrix3d relative =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(model.pose_size());
  pose.segment<3>(PoseColumn(model, bone)) = EulerForRelativeRotation(model, bone, relative);
  Skinner skinner(model);
  skinner.SetPose(pose);
  // Its parent is at rest, so its posed rotation is the relative rotation itself.
  EXPECT_TRUE(skinner.bone_rotation(bone).isApprox(relative, 1e-12));
  EXPECT_EQ(PoseColumn(model, 0), -1);
}

TEST(Motion, TurnMakesOneFullTurnAndRaisesTheArmsSideways) {
  const BodyModel model = testing::MakeStickFigureModel();
  const ProceduralMotionOptions options;
  const int frames = 181;
  const Motion motion = MakeTurnMotion(model, frames, kFps, options);
  ASSERT_EQ(motion.num_frames(), frames);
  EXPECT_DOUBLE_EQ(motion.poses.front()[3], 0.0);
  EXPECT_NEAR(motion.poses.back()[3], 2 * M_PI, 1e-12);
  const auto landmarks = Landmarks(model, motion);
  const double rest_hand = Joint(model, landmarks[0], "left_hand").y();
  const double shoulder = Joint(model, landmarks[0], "left_shoulder").y();
  std::vector<double> left_height;
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    left_height.push_back(Joint(model, landmarks[i], "left_hand").y());
    // Sideways, never through the body: both hands stay well outside the torso.
    EXPECT_GT(DistanceFromTorsoAxis(model, landmarks[i], "left_hand"), 0.35) << i;
    EXPECT_GT(DistanceFromTorsoAxis(model, landmarks[i], "right_hand"), 0.35) << i;
    EXPECT_NEAR(Joint(model, landmarks[i], "left_hand").y(),
                Joint(model, landmarks[i], "right_hand").y(), 1e-9);
  }
  const double highest = *std::max_element(left_height.begin(), left_height.end());
  // The top of a raise: the straight arm (0.55 m) 20 degrees above horizontal.
  EXPECT_NEAR(highest, shoulder + 0.55 * std::sin(options.turn_arm_elevation_rad), 0.01);
  EXPECT_GT(highest, rest_hand + 0.5);
  EXPECT_EQ(CountPeaks(left_height, rest_hand + 0.3), options.turn_arm_cycles);
}

// The same on the embedded model's real rig and mesh proportions: its arms start 45 degrees
// down, go up sideways, and the hands never come near the torso.
TEST(Motion, TurnOnTheDefaultModelRaisesTheHandsAwayFromTheBody) {
  const BodyModel& model = DefaultBodyModel();
  const ProceduralMotionOptions options;
  const Motion motion = MakeTurnMotion(model, 61, kFps, options);
  const auto landmarks = Landmarks(model, motion);
  const double rest_hand = Joint(model, landmarks[0], "left_hand").y();
  const double shoulder = Joint(model, landmarks[0], "left_shoulder").y();
  double highest = -1;
  double closest = 1;
  for (const auto& l : landmarks) {
    highest = std::max(highest, Joint(model, l, "left_hand").y());
    closest = std::min({closest, DistanceFromTorsoAxis(model, l, "left_hand"),
                        DistanceFromTorsoAxis(model, l, "right_hand")});
  }
  EXPECT_GT(highest, shoulder + 0.1);
  EXPECT_GT(highest, rest_hand + 0.4);
  EXPECT_GT(closest, 0.3);
}

TEST(Motion, WalkSwingsLegsInOppositionAndArmsAgainstLegs) {
  const BodyModel model = testing::MakeStickFigureModel();
  const Motion motion = MakeWalkMotion(model, 90, kFps);
  const auto landmarks = Landmarks(model, motion);
  std::vector<double> left_foot, right_foot, left_hand, left_knee_height;
  const Eigen::Vector3d rest_torso = Joint(model, landmarks[0], "torso");
  for (const auto& l : landmarks) {
    left_foot.push_back(Joint(model, l, "left_foot").z());
    right_foot.push_back(Joint(model, l, "right_foot").z());
    left_hand.push_back(Joint(model, l, "left_hand").z());
    // In place: the torso only bobs up and down, by at most walk_bob_m.
    const Eigen::Vector3d moved = Joint(model, l, "torso") - rest_torso;
    EXPECT_NEAR(moved.x(), 0.0, 1e-9);
    EXPECT_NEAR(moved.z(), 0.0, 1e-9);
    EXPECT_LE(std::abs(moved.y()), ProceduralMotionOptions().walk_bob_m + 1e-9);
  }
  EXPECT_GT(*std::max_element(left_foot.begin(), left_foot.end()), 0.15);
  EXPECT_LT(*std::min_element(left_foot.begin(), left_foot.end()), -0.1);
  EXPECT_LT(Correlation(left_foot, right_foot), -0.9);
  EXPECT_LT(Correlation(left_foot, left_hand), -0.8);
}

TEST(Motion, ArmsRaiseOneHandAboveTheHeadWhileTheOtherRests) {
  const BodyModel model = testing::MakeStickFigureModel();
  const ProceduralMotionOptions options;
  const int frames = static_cast<int>(2 * options.arms_cycle_s * kFps);
  const Motion motion = MakeArmsMotion(model, frames, kFps, options);
  const auto landmarks = Landmarks(model, motion);
  const double rest_hand = Joint(model, landmarks[0], "left_hand").y();
  const int left_top = static_cast<int>(0.5 * options.arms_cycle_s * kFps);
  const int right_top = left_top + static_cast<int>(options.arms_cycle_s * kFps);
  EXPECT_GT(Joint(model, landmarks[left_top], "left_hand").y(),
            Joint(model, landmarks[left_top], "head").y());
  EXPECT_NEAR(Joint(model, landmarks[left_top], "right_hand").y(), rest_hand, 1e-9);
  EXPECT_GT(Joint(model, landmarks[right_top], "right_hand").y(),
            Joint(model, landmarks[right_top], "head").y());
  EXPECT_NEAR(Joint(model, landmarks[right_top], "left_hand").y(), rest_hand, 1e-9);
  for (const auto& l : landmarks) {
    EXPECT_GT(DistanceFromTorsoAxis(model, l, "left_hand"), 0.15);
    EXPECT_GT(DistanceFromTorsoAxis(model, l, "right_hand"), 0.15);
  }
}

TEST(Motion, FromSpecDispatchesByNameAndRejectsUnknown) {
  const BodyModel model = testing::MakeStickFigureModel();
  EXPECT_NEAR(MotionFromSpec("turn", model, 11, kFps).poses.back()[3], 2 * M_PI, 1e-12);
  EXPECT_EQ(MotionFromSpec("walk", model, 7, kFps).num_frames(), 7);
  EXPECT_EQ(MotionFromSpec("arms", model, 5, 25.0).fps, 25.0);
  EXPECT_THROW(MotionFromSpec("dance", model, 5, kFps), InputError);
  EXPECT_THROW(MotionFromSpec("bvh:/nonexistent.bvh", model, 5, kFps), InputError);
  EXPECT_THROW(MotionFromSpec("walk", model, 0, kFps), InputError);
}

TEST(Motion, ModelsWithoutTheNamedBonesStayAtRest) {
  const BodyModel model = MakeCylinderModel();
  const Motion motion = MakeArmsMotion(model, 10, kFps);
  for (const auto& pose : motion.poses) EXPECT_EQ(pose.norm(), 0.0);
}

// The scanning poses on the default model, over a full turn in place: where the hands are
// relative to the shoulders and the head, that the pose is held (sway only), and that the lean
// pivots about the soles (the feet stay on the floor).
TEST(Motion, ScanPosesPutTheHandsWhereTheirNamesSay) {
  const BodyModel& model = DefaultBodyModel();
  Skinner skinner(model);
  const Eigen::VectorXd& rest = skinner.rest_vertices();
  double rest_sole = INFINITY, rest_top = -INFINITY;
  for (int v = 0; v < model.num_vertices(); ++v) {
    rest_sole = std::min(rest_sole, rest[3 * v + 1]);
    rest_top = std::max(rest_top, rest[3 * v + 1]);
  }
  const double stature = rest_top - rest_sole;
  for (const char* name : {"tpose", "apose", "psi"}) {
    const Motion motion = MotionFromSpec(name, model, 40, kFps);
    double hand_min = INFINITY, hand_max = -INFINITY, worst_t = 0, sole_drift = 0, top = 0;
    double hand_over_head = INFINITY, a_drop_error = 0;
    Eigen::VectorXd posed;
    for (std::size_t f = 0; f < motion.poses.size(); ++f) {
      skinner.SetPose(motion.poses[f]);
      skinner.PoseVertices(posed);
      Eigen::VectorXd joints;
      skinner.LandmarkJacobians(joints, nullptr, nullptr);
      double sole = INFINITY, head_top = -INFINITY;
      for (int v = 0; v < model.num_vertices(); ++v) {
        sole = std::min(sole, posed[3 * v + 1]);
        head_top = std::max(head_top, posed[3 * v + 1]);
      }
      sole_drift = std::max(sole_drift, std::abs(sole - rest_sole));
      top = std::max(top, head_top);
      for (const char* side : {"left", "right"}) {
        const Eigen::Vector3d shoulder =
            Joint(model, joints, (std::string(side) + "_shoulder").c_str());
        const Eigen::Vector3d hand = Joint(model, joints, (std::string(side) + "_hand").c_str());
        const double rise = hand.y() - shoulder.y();
        hand_min = std::min(hand_min, rise);
        hand_max = std::max(hand_max, rise);
        worst_t = std::max(worst_t, std::abs(rise));
        // A-pose: the shoulder-to-wrist line 45 degrees down.
        a_drop_error =
            std::max(a_drop_error, std::abs(-rise - std::sin(M_PI / 4) * (hand - shoulder).norm()));
        hand_over_head = std::min(hand_over_head, hand.y() - Joint(model, joints, "head").y());
      }
    }
    std::printf(
        "%s: wrist %.3f..%.3f m above the shoulder, %.3f m above the head joint at the "
        "least; highest point %.2f m on a %.2f m body (x%.2f for 1.8 m); soles moved "
        "%.1f mm\n",
        name, hand_min, hand_max, hand_over_head, top - rest_sole, stature,
        1.8 / stature * (top - rest_sole), 1000 * sole_drift);
    EXPECT_LT(hand_max - hand_min, 0.04) << name;  // the pose is held: sway alone moves it
    EXPECT_LT(sole_drift, 0.005) << name;          // the lean pivots about the soles
    const std::string pose = name;
    if (pose == "tpose") {
      EXPECT_LT(worst_t, 0.10);
    } else if (pose == "apose") {
      EXPECT_LT(a_drop_error, 0.03);
    } else {
      EXPECT_GT(hand_over_head, 0.1);
    }
    // Over the sequence the body makes one full turn, as `turn` does.
    EXPECT_NEAR(motion.poses.back()[3] - motion.poses.front()[3], 2 * M_PI, 1e-9) << name;
  }
}

}  // namespace
}  // namespace bodies
