#include "io/landmarks_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

class LandmarksFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              ("bodies_landmarks_" +
               std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
               std::to_string(::getpid()));
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }
  std::string Write(const std::string& text) {
    const std::string path = (folder_ / "landmarks.json").string();
    std::ofstream(path) << text;
    return path;
  }
  // The InputError message of reading `text`, or "" when it reads.
  std::string ReadError(const std::string& text) {
    try {
      ReadLandmarksFile(Write(text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  fs::path folder_;
};

TEST_F(LandmarksFileTest, RoundTripKeepsPositionsNullsAndConfidences) {
  LandmarksFile file;
  file.joints = {"head", "neck"};
  file.frames.push_back({0, {Eigen::Vector3d(0.1, -0.2, 2.5), std::nullopt}, {0.9, 0.0}});
  file.frames.push_back(
      {3, {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(-1, 0.5, 1.75)}, {1.0, 0.5}});
  const std::string path = (folder_ / "out.json").string();
  WriteLandmarksFile(path, file);
  const LandmarksFile back = ReadLandmarksFile(path);
  ASSERT_EQ(back.joints, file.joints);
  ASSERT_EQ(back.frames.size(), 2u);
  EXPECT_EQ(back.frames[1].index, 3);
  EXPECT_FALSE(back.frames[0].positions[1].has_value());
  EXPECT_DOUBLE_EQ(back.frames[0].positions[0]->y(), -0.2);
  EXPECT_DOUBLE_EQ(back.frames[1].positions[1]->z(), 1.75);
  EXPECT_DOUBLE_EQ(back.frames[1].confidence[1], 0.5);
  EXPECT_EQ(back.FindJoint("neck"), 1);
  EXPECT_EQ(back.FindFrame(3), &back.frames[1]);
  EXPECT_EQ(back.FindFrame(2), nullptr);
}

TEST_F(LandmarksFileTest, RejectsWrongJointCountInAFrame) {
  const std::string error = ReadError(
      R"({"joints": ["a", "b"], "frames": [{"index": 0, "positions": [[0,0,1]], "confidence": [1, 1]}]})");
  EXPECT_NE(error.find("landmarks.json"), std::string::npos) << error;
  EXPECT_NE(error.find("1 positions for 2 joints"), std::string::npos) << error;
}

TEST_F(LandmarksFileTest, RejectsNonNumericValues) {
  const std::string error = ReadError(
      R"({"joints": ["a"], "frames": [{"index": 0, "positions": [[0,"x",1]], "confidence": [1]}]})");
  EXPECT_NE(error.find("landmarks.json"), std::string::npos) << error;
  EXPECT_NE(error.find("expected a number"), std::string::npos) << error;
}

TEST_F(LandmarksFileTest, RejectsBadJsonAndConfidenceOutOfRange) {
  EXPECT_NE(ReadError(R"({"joints": [)").find("bad JSON"), std::string::npos);
  EXPECT_NE(
      ReadError(
          R"({"joints": ["a"], "frames": [{"index": 0, "positions": [null], "confidence": [2]}]})")
          .find("outside [0, 1]"),
      std::string::npos);
  EXPECT_NE(
      ReadError(
          R"({"joints": ["a"], "frames": [{"index": 1, "positions": [null], "confidence": [0]},
                                                  {"index": 1, "positions": [null], "confidence": [0]}]})")
          .find("ascending"),
      std::string::npos);
}

// A long recording survives one bad entry: it is skipped (that frame is tracked without
// landmarks) and listed with its problem; a second bad entry of ten is more than 10 %.
TEST_F(LandmarksFileTest, OneMalformedEntryOfTenIsSkippedTwoAreRefused) {
  const auto file_with = [](int bad_a, int bad_b) {
    std::string text = R"({"joints": ["a"], "frames": [)";
    for (int f = 0; f < 10; ++f) {
      text += f > 0 ? ", " : "";
      const bool bad = f == bad_a || f == bad_b;
      text += R"({"index": )" + std::to_string(f) + R"(, "positions": [[0, )" +
              (bad ? std::string(R"("x")") : std::string("0")) + R"(, 2]], "confidence": [1]})";
    }
    return text + "]}";
  };
  const LandmarksFile one = ReadLandmarksFile(Write(file_with(4, 4)));
  ASSERT_EQ(one.frames.size(), 9u);
  EXPECT_EQ(one.FindFrame(4), nullptr);
  ASSERT_NE(one.FindFrame(5), nullptr);
  EXPECT_DOUBLE_EQ(one.FindFrame(5)->positions[0]->z(), 2.0);
  ASSERT_EQ(one.skipped.size(), 1u);
  EXPECT_EQ(one.skipped[0].index, 4);
  EXPECT_NE(
      one.skipped[0].problem.find("landmarks.json: frames[4].positions[0]: expected a number"),
      std::string::npos)
      << one.skipped[0].problem;
  const std::string two = ReadError(file_with(4, 7));
  EXPECT_NE(two.find("landmarks.json: frames[4]"), std::string::npos) << two;
  EXPECT_NE(two.find("and 1 more of the 10 frame entries malformed"), std::string::npos) << two;
}

TEST_F(LandmarksFileTest, WriteRejectsNonFinitePositions) {
  LandmarksFile file;
  file.joints = {"a"};
  file.frames.push_back({0, {Eigen::Vector3d(0, NAN, 1)}, {1.0}});
  EXPECT_THROW(WriteLandmarksFile((folder_ / "nan.json").string(), file), InputError);
  EXPECT_FALSE(fs::exists(folder_ / "nan.json"));
}

}  // namespace
}  // namespace bodies
