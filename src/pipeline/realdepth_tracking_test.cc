// The tracker on real sensor frames (../shared/realdepth; skipped when it is missing): the model
// stays on the person, out-of-view legs stay with the prior, and with the MSR Action3D skeleton
// as features the head and hands stay near the skeleton's. Numbers measured with
// build-real/bench/realdepth_eval (the same settings), thresholds with a margin.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/realdepth.h"
#include "model/default_model.h"
#include "pipeline/tracker.h"
#include "testing/shared_data.h"
#include "vision/static_background.h"

namespace bodies {
namespace {

constexpr double kMillimetres = 0.001;

// The settings of these frames (bench/realdepth_eval.cc explains each): the background is
// removed, so the floor is off (RANSAC would fit one to raised forearms) and an upper body
// (about 0.8 m, head to hips) must pass as a person.
TrackerOptions BackgroundRemovedOptions(const PinholeCamera& camera) {
  TrackerOptions options;
  options.floor.min_inliers = camera.width * camera.height + 1;
  options.segmentation.min_person_height_m = 0.5f;
  return options;
}

// Highest point along the camera's up (-y): of the model at `pose`, and of the person mask.
double ModelTopY(const BodyModel& model, const Eigen::VectorXd& pose) {
  Skinner skinner(model);
  skinner.SetPose(pose);
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  double top = posed[1];
  for (Eigen::Index i = 1; 3 * i < posed.size(); ++i) top = std::min(top, posed[3 * i + 1]);
  return top;
}
double MaskTopY(const Tracker& tracker) {
  double top = 0;
  const Image<std::uint8_t>& mask = tracker.person_mask();
  for (int y = 0; y < mask.height(); ++y)
    for (int x = 0; x < mask.width(); ++x)
      if (mask(x, y) != 0)
        top = std::min(top, static_cast<double>(tracker.points().points()(x, y).y()));
  return top;
}

Eigen::Vector3d LandmarkAt(const BodyModel& model, const Eigen::VectorXd& pose,
                           const std::string& name) {
  Skinner skinner(model);
  skinner.SetPose(pose);
  Eigen::VectorXd landmarks;
  skinner.LandmarkJacobians(landmarks, nullptr, nullptr);
  const int j = model.FindLandmark(name);
  return landmarks.segment<3>(3 * j);
}

TEST(RealDepthTracking, ModelStaysOnSkeltrackUpperBodiesAndLegsStayOutOfView) {
  BODIES_REQUIRE_SHARED(folder, "realdepth/skeltrack_upperbody");
  const BodyModel& model = DefaultBodyModel();
  PinholeCamera camera;  // Kinect v1 defaults: fx = fy = 570.3 fitted better than 525 here
  // Arms down; elbows out; arms half raised (measured overlap 0.951, 0.984, 0.953, discrepancy
  // 2.9, 3.2, 3.3 cm, leg drop 0.80, 0.73, 0.73 m).
  const std::vector<std::string> captures = {"depth-data-1028894671", "depth-data-1234568668",
                                             "depth-data-1078881076"};
  Image<std::uint16_t> depth;
  for (const std::string& capture : captures) {
    SCOPED_TRACE(capture);
    const std::string path = folder + "/" + capture;
    ReadRawDepth16(path, camera.width, camera.height, depth);
    // Default options: the person search sees no floor in these frames and puts the body's top
    // at the top of the region the image's bottom cuts.
    Tracker tracker(model, Eigen::VectorXd());
    Eigen::VectorXd pose = tracker.InitialPose(depth, kMillimetres, camera, nullptr, path);
    EXPECT_FALSE(tracker.floor().found());
    EXPECT_NEAR(ModelTopY(model, pose), MaskTopY(tracker), 0.05);
    for (int k = 0; k < 4; ++k)
      pose = tracker.TrackFrame(depth, kMillimetres, camera, nullptr, pose, false, path);
    EXPECT_GE(tracker.summary().overlap, 0.85);
    EXPECT_LE(tracker.summary().discrepancy_m, 0.045);
    // The legs are below the image: nothing may pull them up into the torso (rest pose: the
    // ankle 0.81 m below the hip).
    for (const char* side : {"left", "right"}) {
      const std::string s(side);
      EXPECT_GE(LandmarkAt(model, pose, s + "_foot").y() - LandmarkAt(model, pose, s + "_hip").y(),
                0.6)
          << side;
    }
  }
}

// Every capture: a person is found without any option set, and no floor (the background was
// removed); with a second person behind (the last two captures), the front one.
TEST(RealDepthTracking, FindsTheFrontPersonInEverySkeltrackCapture) {
  BODIES_REQUIRE_SHARED(folder, "realdepth/skeltrack_upperbody");
  const BodyModel& model = DefaultBodyModel();
  PinholeCamera camera;
  Image<std::uint16_t> depth;
  int found = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    SCOPED_TRACE(entry.path().string());
    ReadRawDepth16(entry.path().string(), camera.width, camera.height, depth);
    Tracker tracker(model, Eigen::VectorXd());
    const Tracker::PersonStart start = tracker.FindPerson(depth, kMillimetres, camera);
    EXPECT_FALSE(tracker.floor().found());
    found += start.found;
    // The man stands at 1.1-1.4 m, the second person at about 1.9 m.
    if (start.found) {
      EXPECT_LT(start.blob.median_depth_m, 1.6);
    }
  }
  EXPECT_EQ(found, 12);
}

// URFD fall-01 (a furnished room, depth only): with the static background of 20 frames spread
// over the sequence, frame 0's person is the moving region that stands on the floor, between
// the office chair at the left and the chair at the right (it took the left chair before).
TEST(RealDepthTracking, FindsTheWalkerAmongTheChairsOfUrfdFromTheFirstFrame) {
  BODIES_REQUIRE_SHARED(folder, "realdepth/urfd_fall01_cam0");
  constexpr double kScale = 6.0 / 65535;  // the dataset's depth_mm = 6000 * raw / 65535
  PinholeCamera camera;
  camera.fx = camera.fy = 525;
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder))
    files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), 98u);
  StaticBackground background;
  constexpr int kSamples = 20;
  background.Start(camera.width, camera.height, kSamples);
  Image<std::uint16_t> depth;
  for (int k = 0; k < kSamples; ++k) {
    ReadDepthPng16(files[static_cast<std::size_t>(k * 98 / kSamples)], depth);
    background.Add(depth, kScale);
  }
  background.Finish();
  ReadDepthPng16(files.front(), depth);
  Tracker tracker(DefaultBodyModel(), Eigen::VectorXd());
  tracker.SetBackground(background.depth_m());
  const Tracker::PersonStart start = tracker.FindPerson(depth, kScale, camera);
  ASSERT_TRUE(start.found);
  EXPECT_TRUE(tracker.floor().found());
  std::printf("URFD frame 0: region at (%.0f, %.0f) px, %.2f m, moving %.2f, stature %.2f m\n",
              start.blob.centroid_px.x(), start.blob.centroid_px.y(), start.blob.median_depth_m,
              start.blob.moving_fraction(), start.stature_m);
  EXPECT_GT(start.blob.moving_fraction(), 0.9);
  EXPECT_GT(start.blob.centroid_px.x(), 350);  // the chairs: x < 200 and x > 500
  EXPECT_LT(start.blob.centroid_px.x(), 500);
  EXPECT_GT(start.blob.median_depth_m, 3.5);  // at the back of the room
  EXPECT_GT(start.stature_m, 1.5);
  EXPECT_LT(start.stature_m, 2.2);
}

struct MsrData {
  std::vector<Image<std::uint16_t>> depth;
  SkeletonSequence skeleton;
  SkeletonCameraFit fit;
};

MsrData ReadMsr(const std::string& folder) {
  MsrData data;
  constexpr int kFrames = 54;
  data.depth.resize(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    char name[32];
    std::snprintf(name, sizeof(name), "/depth/%03d.png", f + 1);
    ReadDepthPng16(folder + name, data.depth[static_cast<std::size_t>(f)]);
  }
  const std::string skeleton = folder + "/a01_s01_e01_skeleton3D.txt";
  data.skeleton = ReadMsrSkeleton(skeleton);
  data.fit = FitCameraToSkeleton(data.depth, data.skeleton, skeleton);
  return data;
}

TEST(RealDepthTracking, MsrCameraFitIsAHalfResolutionKinect) {
  BODIES_REQUIRE_SHARED(folder, "realdepth/msr_action3d_a01_s01_e01");
  const MsrData data = ReadMsr(folder);
  // Measured f = 290.8 px (a 320x240 Kinect v1 depth: 570.3 / 2 = 285), cy = 118.2 (119.5),
  // 5.00 mm per unit (the README's guess), 95 % of the confident joints on the person unmirrored
  // against 69 % mirrored.
  EXPECT_NEAR(data.fit.camera.fx, 285.0, 20.0);
  EXPECT_NEAR(data.fit.camera.cy, 119.5, 8.0);
  EXPECT_NEAR(data.fit.depth_scale, 0.005, 0.0003);
  EXPECT_FALSE(data.fit.mirror_x);
  EXPECT_FALSE(data.fit.swap_sides);
  EXPECT_GE(data.fit.joints_on_person, 0.9);
  EXPECT_LE(data.fit.joints_on_person_mirrored, 0.8);
}

TEST(RealDepthTracking, MsrHeadAndHandsFollowTheSkeletonFeatures) {
  BODIES_REQUIRE_SHARED(folder, "realdepth/msr_action3d_a01_s01_e01");
  const MsrData data = ReadMsr(folder);
  const BodyModel& model = DefaultBodyModel();
  TrackerOptions options = BackgroundRemovedOptions(data.fit.camera);
  // 160x240: a good frame scores 4.3-4.5 cm (bench/realdepth_eval.cc, kMsrMaxDiscrepancyM).
  options.max_discrepancy_m = 0.06;
  Tracker tracker(model, Eigen::VectorXd(), options);
  std::vector<int> msr_of;
  for (const Landmark& landmark : model.landmarks)
    msr_of.push_back(MsrJointForTrackerJoint(landmark.name));
  // Every other frame (7.5 fps), to keep the test short; the arm is raised from frame 30 on.
  constexpr int kStride = 2;
  double head = 0;
  double hands = 0;
  double worst_hand = 0;
  int frames = 0;
  FeatureObservations features;
  const int left_hand = model.FindLandmark("left_hand");
  const int right_hand = model.FindLandmark("right_hand");
  const int head_joint = model.FindLandmark("head");
  for (std::size_t f = 0; f < data.depth.size(); f += kStride) {
    features.positions_in_camera.clear();
    features.confidence.clear();
    for (const int j : msr_of) {
      const SkeletonJoint& joint = data.skeleton.frames[f][static_cast<std::size_t>(j)];
      features.positions_in_camera.push_back(SkeletonToCamera(joint.position, data.fit.mirror_x));
      features.confidence.push_back(joint.confidence);
    }
    tracker.TrackNext(data.depth[f], data.fit.depth_scale, data.fit.camera, &features, folder);
    EXPECT_GE(tracker.summary().overlap, 0.85) << "frame " << f + 1;
    Eigen::VectorXd ours;
    tracker.skinner().LandmarkJacobians(ours, nullptr, nullptr);
    const auto error = [&](int j) {
      return (Eigen::Vector3d(ours.segment<3>(3 * j)) - *features.positions_in_camera[j]).norm();
    };
    head += error(head_joint);
    hands += 0.5 * (error(left_hand) + error(right_hand));
    worst_hand = std::max({worst_hand, error(left_hand), error(right_hand)});
    ++frames;
  }
  // Measured on these 27 frames: head 9.3 cm (the Kinect head joint sits higher in the head than
  // ours, DESIGN.md's midpoint of the head joints), hands 3.3 cm, the worst hand 10.3 cm.
  EXPECT_LE(head / frames, 0.13);
  EXPECT_LE(hands / frames, 0.06);
  EXPECT_LE(worst_hand, 0.2);
}

}  // namespace
}  // namespace bodies
