#include "io/bvh_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "core/rotation.h"
#include "testing/shared_data.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

// Root with 6 channels in an unusual order, one joint with rotations X Z Y, one End Site.
constexpr const char* kSmallClip = R"(HIERARCHY
ROOT hips
{
  OFFSET 0 0 0
  CHANNELS 6 Zrotation Xposition Yposition Zposition Yrotation Xrotation
  JOINT arm
  {
    OFFSET 10 0 0
    CHANNELS 3 Xrotation Zrotation Yrotation
    End Site
    {
      OFFSET 0 -5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.04
0 1 2 3 0 0 0 0 0
90 0 100 0 0 0 0 0 90
)";

class BvhReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (fs::temp_directory_path() /
             ("bodies_bvh_" +
              std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
              std::to_string(::getpid()) + ".bvh"))
                .string();
  }
  void TearDown() override { fs::remove(path_); }
  std::string Error(const std::string& text) {
    std::ofstream(path_, std::ios::trunc) << text;
    try {
      ReadBvh(path_);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  std::string path_;
};

TEST_F(BvhReaderTest, ParsesHierarchyChannelsAndMotion) {
  std::ofstream(path_) << kSmallClip;
  const BvhClip clip = ReadBvh(path_);
  ASSERT_EQ(clip.joints.size(), 3u);
  EXPECT_EQ(clip.joints[2].name, "arm_end");
  EXPECT_TRUE(clip.joints[2].end_site);
  EXPECT_EQ(clip.joints[2].parent, 1);
  EXPECT_EQ(clip.num_channels, 9);
  EXPECT_EQ(clip.joints[1].first_channel, 6);
  EXPECT_EQ(clip.num_frames(), 2);
  EXPECT_NEAR(clip.fps(), 25.0, 1e-12);
  EXPECT_NEAR(clip.motion(1, 0), M_PI / 2, 1e-12);  // degrees became radians
  EXPECT_DOUBLE_EQ(clip.motion(1, 2), 100.0);       // positions stay in file units
  std::vector<Eigen::Matrix3d> rotations;
  std::vector<Eigen::Vector3d> positions;
  clip.WorldPose(0, rotations, positions);
  EXPECT_TRUE(positions[0].isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(positions[2].isApprox(Eigen::Vector3d(11, -3, 3)));
  // Frame 1: root turns 90 deg about Z (x -> y), the arm 90 deg about its Y: the end site offset
  // (0, -5, 0) lies on that axis, so only the root turn moves it: (0, -5) -> (5, 0).
  clip.WorldPose(1, rotations, positions);
  EXPECT_TRUE(positions[1].isApprox(Eigen::Vector3d(0, 110, 0), 1e-9)) << positions[1].transpose();
  EXPECT_TRUE(positions[2].isApprox(Eigen::Vector3d(5, 110, 0), 1e-9)) << positions[2].transpose();
  EXPECT_TRUE(clip.LocalRotation(1, 1).isApprox(ElementaryRotation(1, M_PI / 2)));
}

TEST_F(BvhReaderTest, ErrorsNameFileAndLine) {
  std::string text = kSmallClip;
  text.replace(text.find("CHANNELS 3 Xrotation"), 20, "CHANNELS 3 Wrotation");
  EXPECT_NE(Error(text).find(".bvh:9: unknown channel 'Wrotation'"), std::string::npos)
      << Error(text);

  text = kSmallClip;
  text.replace(text.find("90 0 100"), 2, "9x");
  EXPECT_NE(Error(text).find(".bvh:20: expected a channel value, got '9x'"), std::string::npos)
      << Error(text);
}

TEST_F(BvhReaderTest, RejectsShortFramesAndFrameCountMismatch) {
  std::string text = kSmallClip;
  text.replace(text.find("0 0 0 0 0\n90"), 10, "0 0 0 0\n90");
  EXPECT_NE(Error(text).find(".bvh:19: frame has 8 values, the hierarchy declares 9"),
            std::string::npos)
      << Error(text);
  text = kSmallClip;
  text.replace(text.find("Frames: 2"), 9, "Frames: 3");
  EXPECT_NE(Error(text).find("header says 3 frames, file has 2"), std::string::npos) << Error(text);
  text = kSmallClip;
  text.replace(text.find("Frames: 2"), 9, "Frames: 1");
  EXPECT_NE(Error(text).find("more motion values than 1 frames x 9 channels"), std::string::npos)
      << Error(text);
  EXPECT_NE(Error("HIERARCHY\nROOT hips\n{\n  OFFSET 0 0\n").find(".bvh:5: unexpected end of file"),
            std::string::npos);
}

// 100,000 nested joints (3.5 MB) overflowed the stack of the recursive hierarchy parser (ASan
// stack-overflow in fuzz/fuzz_bvh.cc on that file; too large for libFuzzer's default inputs).
TEST_F(BvhReaderTest, DeeplyNestedJointsAreAnInputErrorNotAStackOverflow) {
  constexpr int kLevels = 100000;
  std::string text = "HIERARCHY\nROOT r\n{ OFFSET 0 0 0 CHANNELS 0\n";
  for (int k = 0; k < kLevels; ++k) text += "JOINT j { OFFSET 0 0 0 CHANNELS 0\n";
  text += std::string(kLevels + 1, '}') + "\nMOTION\nFrames: 1\nFrame Time: 0.1\n\n";
  EXPECT_NE(Error(text).find(".bvh:1004: joints nested deeper than 1000 levels"), std::string::npos)
      << Error(text);
}

// Every staged clip parses; frame 0 of the CMU clips is the converter's T-pose, centimetres, Y up.
TEST(BvhReader, ParsesAllSharedClips) {
  BODIES_REQUIRE_SHARED(mocap, "mocap");
  int files = 0;
  for (const auto& folder : {"cmu", "bandai"}) {
    for (const auto& entry : fs::directory_iterator(fs::path(mocap) / folder)) {
      if (entry.path().extension() != ".bvh") continue;
      const BvhClip clip = ReadBvh(entry.path().string());
      EXPECT_GT(clip.num_frames(), 50) << entry.path();
      EXPECT_EQ(clip.num_channels, 132) << entry.path();
      ++files;
    }
  }
  EXPECT_EQ(files, 57);
  const BvhClip cmu = ReadBvh(mocap + "/cmu/02_01.bvh");
  std::vector<Eigen::Matrix3d> rotations;
  std::vector<Eigen::Vector3d> positions;
  cmu.WorldPose(0, rotations, positions);
  const Eigen::Vector3d shoulder = positions[cmu.Find("lShldr")];
  const Eigen::Vector3d hand = positions[cmu.Find("lHand")];
  EXPECT_GT(hand.x() - shoulder.x(), 40.0);  // arm along +X (the left), in cm
  EXPECT_NEAR(hand.y(), shoulder.y(), 5.0);  // horizontal: a T-pose
  EXPECT_GT(positions[cmu.Find("head")].y(), positions[cmu.Find("hip")].y() + 40.0);
}

}  // namespace
}  // namespace bodies
