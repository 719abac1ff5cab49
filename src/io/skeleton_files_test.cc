#include "io/skeleton_files.h"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "core/error.h"
#include "model/body_model.h"
#include "testing/input_error.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

using testing::TempFolder;

using testing::ErrorOf;

int Joint(const std::string& name) {
  const auto& names = TrackerJointNames();
  return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
}

TEST(Nite15Skeleton, ReadsTheCad60LayoutInMillimetres) {
  TempFolder folder;
  const std::string path = folder.File("cad60.txt");
  // File joint k at (10k + 1, 10k + 2, 2000 + k) mm; joint 12 (right hand) lost.
  std::ostringstream line;
  line << "1,";
  for (int k = 0; k < 15; ++k) {
    if (k < 11)
      for (int o = 0; o < 10; ++o) line << (o < 9 ? 0.5 : 1) << ",";
    line << 10 * k + 1 << "," << 10 * k + 2 << "," << 2000 + k << "," << (k == 12 ? 0 : 1) << ",";
  }
  std::ofstream(path) << line.str() << "\n" << line.str() << "\nEND\n";
  const TrackerSkeleton skeleton = ReadNite15Skeleton(path);
  ASSERT_EQ(skeleton.frames.size(), 2u);
  const auto& frame = skeleton.frames[1];
  EXPECT_TRUE(frame[Joint("head")].position.isApprox(Eigen::Vector3d(0.001, 0.002, 2.0)));
  // The file's order after the 11 oriented joints: left hand, right hand, left foot, right foot.
  EXPECT_TRUE(frame[Joint("left_hand")].position.isApprox(Eigen::Vector3d(0.111, 0.112, 2.011)));
  EXPECT_TRUE(frame[Joint("right_foot")].position.isApprox(Eigen::Vector3d(0.141, 0.142, 2.014)));
  EXPECT_TRUE(
      frame[Joint("right_shoulder")].position.isApprox(Eigen::Vector3d(0.051, 0.052, 2.005)));
  EXPECT_EQ(frame[Joint("right_hand")].confidence, 0.0);
  EXPECT_EQ(frame[Joint("left_hand")].confidence, 1.0);

  std::ofstream(path) << line.str() << "\n1,2,3,4\n";
  const std::string message = ErrorOf([&] { ReadNite15Skeleton(path); });
  EXPECT_NE(message.find(path + ":2: 4 values, a CAD-60 frame line has 171"), std::string::npos)
      << message;
}

TEST(Kinect2Skeleton, ReadsTheFirstBodyOfTheNtuLayout) {
  TempFolder folder;
  const std::string path = folder.File("s.skeleton");
  std::ostringstream text;
  text << "2\n2\n";
  for (int body = 0; body < 2; ++body) {
    text << "72057594037931101 0 1 1 1 1 0 0.02 -0.1 2\n25\n";
    for (int j = 0; j < 25; ++j) {
      text << (body == 0 ? 0.01 * j : 9.0) << " " << 0.02 * j << " " << 2 + 0.001 * j
           << " 200 150 900 500 1 0 0 0 " << (j == 6 ? 1 : 2) << "\n";
    }
  }
  text << "0\n";
  std::ofstream(path) << text.str();
  const TrackerSkeleton skeleton = ReadKinect2Skeleton(path);
  ASSERT_EQ(skeleton.frames.size(), 2u);
  const auto& first = skeleton.frames[0];
  // Our neck is Kinect's SpineShoulder (20), our hand its wrist (6), our foot its ankle (18).
  EXPECT_TRUE(first[Joint("neck")].position.isApprox(Eigen::Vector3d(0.20, 0.40, 2.020)));
  EXPECT_TRUE(first[Joint("left_hand")].position.isApprox(Eigen::Vector3d(0.06, 0.12, 2.006)));
  EXPECT_TRUE(first[Joint("right_foot")].position.isApprox(Eigen::Vector3d(0.18, 0.36, 2.018)));
  EXPECT_EQ(first[Joint("left_hand")].confidence, 0.5);  // trackingState 1: inferred
  EXPECT_EQ(first[Joint("head")].confidence, 1.0);
  for (const SkeletonJoint& joint : skeleton.frames[1]) EXPECT_EQ(joint.confidence, 0.0);

  std::string shortened = text.str();
  shortened.replace(shortened.find(" 200 150 900 500 1 0 0 0 2\n"), 27,
                    " 200 150 900 500 1 0 0 0\n");
  std::ofstream(path) << shortened;
  const std::string message = ErrorOf([&] { ReadKinect2Skeleton(path); });
  EXPECT_NE(message.find(path + ":5: 11 numbers on a joint line, expected 12"), std::string::npos)
      << message;
}

// A person facing the camera, off the image's centre, right arm raised (asymmetric, so that a
// mirrored skeleton misses the body), in the OpenCV camera frame.
std::map<std::string, Eigen::Vector3d> PersonInCamera() {
  return {{"head", {0.40, -0.55, 2.5}},
          {"neck", {0.40, -0.32, 2.5}},
          {"torso", {0.40, 0.0, 2.5}},
          {"left_shoulder", {0.58, -0.28, 2.5}},
          {"left_elbow", {0.62, 0.0, 2.5}},
          {"left_hand", {0.64, 0.22, 2.5}},
          {"right_shoulder", {0.22, -0.28, 2.5}},
          {"right_elbow", {0.10, -0.50, 2.5}},
          {"right_hand", {0.05, -0.75, 2.5}},
          {"left_hip", {0.50, 0.25, 2.5}},
          {"left_knee", {0.50, 0.65, 2.5}},
          {"left_foot", {0.50, 1.00, 2.5}},
          {"right_hip", {0.30, 0.25, 2.5}},
          {"right_knee", {0.30, 0.65, 2.5}},
          {"right_foot", {0.30, 1.00, 2.5}}};
}

struct Scene {
  PinholeCamera camera;
  Image<std::uint16_t> depth;  // mm: a disc of surface 10 cm in front of every joint
};

Scene RenderPerson() {
  Scene scene;
  scene.camera = {160, 120, 140, 140, 79.5, 59.5};
  scene.depth.Resize(160, 120, 0);
  for (const auto& [name, p] : PersonInCamera()) {
    const Eigen::Vector2d uv = scene.camera.Project(p);
    for (int y = 0; y < 120; ++y)
      for (int x = 0; x < 160; ++x)
        if ((Eigen::Vector2d(x, y) - uv).norm() < 5)
          scene.depth(x, y) = static_cast<std::uint16_t>(1000 * (p.z() - 0.1));
  }
  return scene;
}

std::string SwappedLabel(const std::string& name) {
  std::string label;
  if (name.rfind("left_", 0) == 0) return label.append("right_").append(name, 5);
  if (name.rfind("right_", 0) == 0) return label.append("left_").append(name, 6);
  return name;
}

// The person as a tracker file would hold them: y up, x mirrored or not, sides swapped or not.
std::vector<SkeletonJoint> FileFrame(bool mirror_x, bool swap_sides) {
  std::vector<SkeletonJoint> frame(15);
  for (const auto& [name, p] : PersonInCamera()) {
    const std::string label = swap_sides ? SwappedLabel(name) : name;
    frame[Joint(label)] = {SkeletonToCamera(p, mirror_x), 1.0};
  }
  return frame;
}

// Found by fuzz/fuzz_skeleton.cc: a count beyond int's range was cast to int (UB, UBSan abort).
TEST(Kinect2Skeleton, ACountBeyondTheIntRangeIsAnInputError) {
  TempFolder folder;
  const std::string path = folder.File("huge.skeleton");
  std::ofstream(path) << "8.88889e+111\n";
  const std::string message = ErrorOf([&] { ReadKinect2Skeleton(path); });
  EXPECT_NE(message.find(path + ":1: the frame count must be a count"), std::string::npos)
      << message;
}

TEST(SkeletonConvention, DetectsMirroredXFromTheDepth) {
  const Scene scene = RenderPerson();
  SkeletonConventionDetector detector(scene.camera, 0.001);
  for (int f = 0; f < 3; ++f) detector.AddFrame(FileFrame(true, false), scene.depth);
  const SkeletonConvention c = detector.Result();
  EXPECT_TRUE(c.mirror_x);
  EXPECT_FALSE(c.swap_sides);
  EXPECT_EQ(c.confident_joints, 45);
  EXPECT_DOUBLE_EQ(c.on_depth_mirrored, 1.0);
  EXPECT_LT(c.on_depth_unmirrored, 0.2);
  EXPECT_EQ(c.frames_facing_camera, 3);
  EXPECT_EQ(c.frames_facing_away, 0);
}

TEST(SkeletonConvention, DetectsSwappedSidesOfAnUnmirroredFile) {
  const Scene scene = RenderPerson();
  SkeletonConventionDetector detector(scene.camera, 0.001);
  for (int f = 0; f < 2; ++f) detector.AddFrame(FileFrame(false, true), scene.depth);
  const SkeletonConvention c = detector.Result();
  EXPECT_FALSE(c.mirror_x);
  EXPECT_TRUE(c.swap_sides);
  EXPECT_DOUBLE_EQ(c.on_depth_unmirrored, 1.0);
  EXPECT_EQ(c.frames_facing_away, 2);
}

TEST(SkeletonConvention, ToLandmarksUndoesBothConventions) {
  const Scene scene = RenderPerson();
  TrackerSkeleton skeleton;
  skeleton.frames = {FileFrame(true, true), FileFrame(true, true)};
  skeleton.frames[1][Joint("head")].confidence = 0;  // lost
  SkeletonConventionDetector detector(scene.camera, 0.001);
  for (const auto& frame : skeleton.frames) detector.AddFrame(frame, scene.depth);
  const SkeletonConvention c = detector.Result();
  ASSERT_TRUE(c.mirror_x);
  ASSERT_TRUE(c.swap_sides);
  const LandmarksFile landmarks = ToLandmarks(skeleton, 2, c);
  ASSERT_EQ(landmarks.frames.size(), 2u);
  EXPECT_EQ(landmarks.joints, TrackerJointNames());
  for (const auto& [name, p] : PersonInCamera()) {
    const int j = landmarks.FindJoint(name);
    ASSERT_TRUE(landmarks.frames[0].positions[static_cast<std::size_t>(j)]) << name;
    EXPECT_TRUE(landmarks.frames[0].positions[static_cast<std::size_t>(j)]->isApprox(p)) << name;
  }
  EXPECT_FALSE(landmarks.frames[1].positions[static_cast<std::size_t>(Joint("head"))]);
  EXPECT_EQ(landmarks.frames[1].confidence[static_cast<std::size_t>(Joint("head"))], 0.0);
}

TEST(SkeletonFormat, ParsesTheThreeNamesAndRejectsOthers) {
  EXPECT_EQ(ParseSkeletonFormat("nite15", "x"), SkeletonFormat::kNite15);
  EXPECT_EQ(ParseSkeletonFormat("kinect2", "x"), SkeletonFormat::kKinect2);
  EXPECT_EQ(ParseSkeletonFormat("msr20", "x"), SkeletonFormat::kMsr20);
  EXPECT_NE(ErrorOf([] {
              ParseSkeletonFormat("openpose", "--skeleton-format");
            }).find("--skeleton-format: unknown skeleton format 'openpose'"),
            std::string::npos);
}

}  // namespace
}  // namespace bodies
