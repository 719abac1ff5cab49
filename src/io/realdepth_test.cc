#include "io/realdepth.h"

#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "testing/input_error.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

using testing::TempFolder;

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

using testing::ErrorOf;

TEST(RawDepth16, ReadsLittleEndianRowMajorValues) {
  TempFolder folder;
  const std::string path = folder.File("frame");
  // 3 x 2 values 0x0102, 0x0304, ... written byte by byte, low byte first.
  std::string bytes;
  for (int i = 0; i < 6; ++i) {
    bytes.push_back(static_cast<char>(2 * i + 2));
    bytes.push_back(static_cast<char>(2 * i + 1));
  }
  WriteText(path, bytes);
  Image<std::uint16_t> depth;
  ReadRawDepth16(path, 3, 2, depth);
  ASSERT_EQ(depth.width(), 3);
  ASSERT_EQ(depth.height(), 2);
  EXPECT_EQ(depth(0, 0), 0x0102);
  EXPECT_EQ(depth(2, 0), 0x0506);
  EXPECT_EQ(depth(0, 1), 0x0708);
  EXPECT_EQ(depth(2, 1), 0x0B0C);
}

TEST(RawDepth16, WrongSizeNamesTheFileAndBothSizes) {
  TempFolder folder;
  const std::string path = folder.File("short");
  WriteText(path, std::string(10, '\0'));
  Image<std::uint16_t> depth;
  const std::string message = ErrorOf([&] { ReadRawDepth16(path, 3, 2, depth); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("10 bytes"), std::string::npos) << message;
  EXPECT_NE(message.find("needs 12"), std::string::npos) << message;
  EXPECT_NE(ErrorOf([&] { ReadRawDepth16(folder.File("missing"), 3, 2, depth); }).find("missing"),
            std::string::npos);
}

TEST(DepthPng16, ReadsA16BitPngOfAnySize) {
  TempFolder folder;
  const std::string path = folder.File("d.png");
  cv::Mat image(4, 2, CV_16UC1, cv::Scalar(0));
  image.at<std::uint16_t>(3, 1) = 556;
  image.at<std::uint16_t>(0, 0) = 65535;
  ASSERT_TRUE(cv::imwrite(path, image));
  Image<std::uint16_t> depth;
  ReadDepthPng16(path, depth);
  ASSERT_EQ(depth.width(), 2);
  ASSERT_EQ(depth.height(), 4);
  EXPECT_EQ(depth(1, 3), 556);
  EXPECT_EQ(depth(0, 0), 65535);
  EXPECT_EQ(depth(1, 0), 0);
}

TEST(DepthPng16, EightBitOrCorruptPngIsAnInputErrorNamingTheFile) {
  TempFolder folder;
  const std::string grey8 = folder.File("grey8.png");
  ASSERT_TRUE(cv::imwrite(grey8, cv::Mat(2, 2, CV_8UC1, cv::Scalar(7))));
  Image<std::uint16_t> depth;
  const std::string message = ErrorOf([&] { ReadDepthPng16(grey8, depth); });
  EXPECT_NE(message.find(grey8), std::string::npos) << message;
  EXPECT_NE(message.find("16-bit"), std::string::npos) << message;
  const std::string corrupt = folder.File("corrupt.png");
  WriteText(corrupt, "\x89PNG not really");
  EXPECT_NE(ErrorOf([&] { ReadDepthPng16(corrupt, depth); }).find(corrupt), std::string::npos);
}

TEST(MsrSkeleton, SplitsLinesIntoFramesOfJoints) {
  TempFolder folder;
  const std::string path = folder.File("s.txt");
  WriteText(path, "0.1 0.2 2.5 1.0\n-0.3 0.4 2.6 0.5\r\n\n1 2 3 0\n4 5 6 1\n");
  const SkeletonSequence skeleton = ReadMsrSkeleton(path, 2);
  ASSERT_EQ(skeleton.frames.size(), 2u);
  ASSERT_EQ(skeleton.frames[0].size(), 2u);
  EXPECT_DOUBLE_EQ(skeleton.frames[0][1].position.x(), -0.3);
  EXPECT_DOUBLE_EQ(skeleton.frames[0][1].confidence, 0.5);
  EXPECT_DOUBLE_EQ(skeleton.frames[1][1].position.z(), 6.0);
}

TEST(MsrSkeleton, BadLinesAndCountsNameTheFileAndLine) {
  TempFolder folder;
  const std::string path = folder.File("bad.txt");
  WriteText(path, "0 0 2 1\n0 nan 2 1\n");
  EXPECT_NE(ErrorOf([&] { ReadMsrSkeleton(path, 2); }).find(path + ":2:"), std::string::npos);
  WriteText(path, "0 0 2 1\n0 0 2 1.5\n");
  EXPECT_NE(ErrorOf([&] { ReadMsrSkeleton(path, 2); }).find("confidence"), std::string::npos);
  WriteText(path, "0 0 2 1\n0 0 2 1\n0 0 2 1\n");
  EXPECT_NE(ErrorOf([&] { ReadMsrSkeleton(path, 2); }).find("3 joint lines"), std::string::npos);
  WriteText(path, "0 0 2\n");
  EXPECT_NE(ErrorOf([&] { ReadMsrSkeleton(path, 1); }).find(path + ":1:"), std::string::npos);
}

// A synthetic person seen by a known camera: a box from the crown to the soles around the spine's
// column, a raised left hand to one side (so that only the unmirrored x puts it on the person),
// and the depth of the surface 10 cm in front of the joints.
TEST(SkeletonCameraFit, RecoversAKnownCameraAndDepthScale) {
  PinholeCamera truth;
  truth.width = 160;
  truth.height = 240;
  truth.fx = truth.fy = 300.0;
  truth.cx = 80.0;
  truth.cy = 120.0;
  constexpr double kScale = 0.005;
  const SkeletonCameraFitOptions options;
  SkeletonSequence skeleton;
  skeleton.joints_per_frame = kMsrJointCount;
  std::vector<Image<std::uint16_t>> depth;
  for (const double z : {2.5, 2.8}) {
    std::vector<SkeletonJoint> joints(kMsrJointCount);
    for (SkeletonJoint& joint : joints) joint = {Eigen::Vector3d(0.05, 0.2, z), 1.0};
    joints[19].position.y() = 0.7;                              // head
    joints[15].position.y() = joints[16].position.y() = -0.80;  // ankles
    joints[2].position.y() = 0.45;                              // neck
    joints[6].position.y() = 0.0;                               // hip centre
    joints[12].position = Eigen::Vector3d(0.45, 0.7, z);        // left hand, raised
    const auto to_pixel = [&](double x, double y) {
      return truth.Project(Eigen::Vector3d(x, -y, z));
    };
    const Eigen::Vector2d crown = to_pixel(0.05, 0.7 + options.head_centre_to_crown_m);
    const Eigen::Vector2d sole = to_pixel(0.05, -0.80 - options.ankle_to_sole_m);
    Image<std::uint16_t> frame(truth.width, truth.height, 0);
    const auto raw =
        static_cast<std::uint16_t>(std::lround((z - options.joint_behind_surface_m) / kScale));
    const auto fill = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      for (int y = static_cast<int>(std::lround(a.y())); y <= std::lround(b.y()); ++y)
        for (int x = static_cast<int>(std::lround(a.x())); x <= std::lround(b.x()); ++x)
          frame(x, y) = raw;
    };
    fill({to_pixel(-0.15, 0).x(), crown.y()}, {to_pixel(0.25, 0).x(), sole.y()});
    fill(to_pixel(0.40, 0.75), to_pixel(0.50, 0.5));  // the raised arm
    depth.push_back(frame);
    skeleton.frames.push_back(joints);
  }
  const SkeletonCameraFit fit = FitCameraToSkeleton(depth, skeleton, "synthetic");
  EXPECT_EQ(fit.frames_used, 2);
  // Rows and columns are whole pixels: half a pixel of rounding over a ~220 px tall person.
  EXPECT_NEAR(fit.camera.fx, truth.fx, 0.01 * truth.fx);
  EXPECT_NEAR(fit.camera.cy, truth.cy, 1.0);
  EXPECT_NEAR(fit.camera.cx, truth.cx, 1.0);
  EXPECT_NEAR(fit.depth_scale, kScale, 0.002 * kScale);
  EXPECT_FALSE(fit.mirror_x);
  EXPECT_DOUBLE_EQ(fit.joints_on_person, 1.0);
  EXPECT_LT(fit.joints_on_person_mirrored, 1.0);
}

TEST(SkeletonCameraFit, NoWholePersonInViewIsAnInputError) {
  SkeletonSequence skeleton;
  skeleton.joints_per_frame = kMsrJointCount;
  skeleton.frames.assign(2, std::vector<SkeletonJoint>(kMsrJointCount));
  // The person touches the top row in every frame: the crown is not seen.
  std::vector<Image<std::uint16_t>> depth(2, Image<std::uint16_t>(8, 8, 500));
  const std::string message = ErrorOf([&] { FitCameraToSkeleton(depth, skeleton, "clip"); });
  EXPECT_NE(message.find("clip: fewer than two frames"), std::string::npos) << message;
}

TEST(MsrSkeleton, NamesTwentyJointsWithHeadLast) {
  EXPECT_STREQ(MsrJointNames()[19], "head");
  EXPECT_STREQ(MsrJointNames()[2], "neck");
  EXPECT_STREQ(MsrJointNames()[12], "left_hand");
  EXPECT_STREQ(MsrJointNames()[0], "right_shoulder");
}

}  // namespace
}  // namespace bodies
