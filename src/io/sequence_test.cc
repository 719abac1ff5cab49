#include "io/sequence.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "core/error.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 8;
constexpr int kHeight = 6;
constexpr int kFrames = 3;

class SequenceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = (fs::temp_directory_path() /
               ("bodies_seq_" +
                std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
                std::to_string(::getpid())))
                  .string();
    fs::remove_all(folder_);
    info_.fps = 25;
    info_.camera.width = kWidth;
    info_.camera.height = kHeight;
    info_.camera.fx = 10;
    info_.camera.fy = 11;
    info_.camera.cx = 3.5;
    info_.camera.cy = 2.5;
    info_.depth_scale = 0.0005;
    info_.rgb_pattern = "rgb/%06d.png";
    info_.frames = kFrames;
    info_.landmarks = "landmarks.json";
  }
  void TearDown() override { fs::remove_all(folder_); }

  // A complete, valid sequence: depth value x + 10 y + 100 frame, RGB (frame, x, y).
  void WriteValidSequence() {
    SequenceWriter writer(folder_, info_);
    Image<std::uint16_t> depth(kWidth, kHeight);
    Image<Rgb8> rgb(kWidth, kHeight);
    for (int f = 0; f < kFrames; ++f) {
      for (int y = 0; y < kHeight; ++y) {
        for (int x = 0; x < kWidth; ++x) {
          depth(x, y) =
              static_cast<std::uint16_t>(1000 * f + 10 * y + x + 60000 * (x == 0 && y == 0));
          rgb(x, y) = {static_cast<std::uint8_t>(f), static_cast<std::uint8_t>(x),
                       static_cast<std::uint8_t>(y)};
        }
      }
      writer.WriteDepth(f, depth);
      writer.WriteRgb(f, rgb);
    }
    LandmarksFile landmarks;
    landmarks.joints = {"head"};
    landmarks.frames.push_back({1, {Eigen::Vector3d(0, 0, 2)}, {1.0}});
    writer.WriteLandmarks(landmarks);
  }
  std::string Path(const std::string& relative) const {
    return (fs::path(folder_) / relative).string();
  }
  void Overwrite(const std::string& relative, const std::string& text) const {
    std::ofstream(Path(relative), std::ios::trunc) << text;
  }
  // The InputError message of opening the folder and reading every frame, or "" when all reads.
  std::string OpenError() const {
    try {
      SequenceReader reader(folder_);
      Image<std::uint16_t> depth;
      Image<Rgb8> rgb;
      for (int f = 0; f < reader.num_frames(); ++f) {
        reader.ReadDepth(f, depth);
        reader.ReadRgb(f, rgb);
      }
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }

  std::string folder_;
  SequenceInfo info_;
};

TEST_F(SequenceTest, WrittenSequenceReadsBackExactly) {
  WriteValidSequence();
  SequenceReader reader(folder_);
  EXPECT_DOUBLE_EQ(reader.info().fps, 25);
  EXPECT_DOUBLE_EQ(reader.info().camera.fy, 11);
  EXPECT_DOUBLE_EQ(reader.info().depth_scale, 0.0005);
  EXPECT_EQ(reader.num_frames(), kFrames);
  ASSERT_EQ(reader.landmarks().frames.size(), 1u);
  EXPECT_DOUBLE_EQ(reader.landmarks().frames[0].positions[0]->z(), 2.0);
  Image<std::uint16_t> depth;
  Image<Rgb8> rgb;
  reader.ReadDepth(2, depth);
  reader.ReadRgb(2, rgb);
  ASSERT_EQ(depth.width(), kWidth);
  EXPECT_EQ(depth(0, 0), 62000);  // above 8 bits: the PNG really is 16-bit
  EXPECT_EQ(depth(7, 5), 2057);
  EXPECT_EQ(rgb(7, 5)[0], 2);
  EXPECT_EQ(rgb(7, 5)[1], 7);
  EXPECT_EQ(rgb(7, 5)[2], 5);
  EXPECT_EQ(OpenError(), "");
}

TEST_F(SequenceTest, SequenceWithoutRgbOrLandmarksWritesNulls) {
  info_.rgb_pattern.clear();
  info_.landmarks.clear();
  {
    SequenceWriter writer(folder_, info_);
    const Image<std::uint16_t> depth(kWidth, kHeight, 1234);
    for (int f = 0; f < kFrames; ++f) writer.WriteDepth(f, depth);
  }
  std::ifstream in(Path("sequence.json"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"rgb\": null"), std::string::npos) << text;
  SequenceReader reader(folder_);
  EXPECT_FALSE(reader.info().has_rgb());
  EXPECT_FALSE(reader.info().has_landmarks());
  EXPECT_TRUE(reader.landmarks().frames.empty());
}

TEST_F(SequenceTest, RejectsMissingSequenceJson) {
  fs::create_directories(folder_);
  const std::string error = OpenError();
  EXPECT_NE(error.find("sequence.json: missing"), std::string::npos) << error;
}

TEST_F(SequenceTest, RejectsBadJsonAndWrongFormat) {
  WriteValidSequence();
  Overwrite("sequence.json", "{\"format\": ");
  EXPECT_NE(OpenError().find("sequence.json: bad JSON"), std::string::npos);
  Overwrite("sequence.json", R"({"format": "bodies-seq/2"})");
  const std::string error = OpenError();
  EXPECT_NE(error.find("sequence.json: \"format\" is \"bodies-seq/2\""), std::string::npos)
      << error;
}

TEST_F(SequenceTest, RejectsMissingFrame) {
  WriteValidSequence();
  fs::remove(Path("depth/000001.png"));
  const std::string error = OpenError();
  EXPECT_NE(error.find("000001.png: missing frame"), std::string::npos) << error;
}

TEST_F(SequenceTest, RejectsFewerFrameFilesThanDeclared) {
  WriteValidSequence();
  std::ifstream in(Path("sequence.json"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  text.replace(text.find("\"frames\": 3"), 11, "\"frames\": 5");
  Overwrite("sequence.json", text);
  const std::string error = OpenError();
  EXPECT_NE(error.find("000003.png: missing frame: 2 of the 5 frames sequence.json names are "
                       "missing (more than 10 %)"),
            std::string::npos)
      << error;
}

// One missing frame of ten (10 %) is a lost frame, not a refused sequence: the reader opens and
// the read of that frame alone fails, naming it; two of ten are refused when the reader opens.
TEST_F(SequenceTest, OneMissingFrameOfTenIsLeftToTheReadOfThatFrame) {
  info_.frames = 10;
  info_.rgb_pattern.clear();
  info_.landmarks.clear();
  {
    SequenceWriter writer(folder_, info_);
    const Image<std::uint16_t> depth(kWidth, kHeight, 1234);
    for (int f = 0; f < info_.frames; ++f) writer.WriteDepth(f, depth);
  }
  fs::remove(Path("depth/000004.png"));
  SequenceReader reader(folder_);
  EXPECT_EQ(reader.missing_depth_frames(), 1);
  Image<std::uint16_t> depth;
  reader.ReadDepth(3, depth);
  EXPECT_EQ(depth(1, 1), 1234);
  try {
    reader.ReadDepth(4, depth);
    FAIL() << "frame 4 is missing";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000004.png: missing or unreadable frame"),
              std::string::npos)
        << e.what();
  }
  reader.ReadDepth(5, depth);
  EXPECT_EQ(depth(1, 1), 1234);
  fs::remove(Path("depth/000007.png"));
  const std::string error = OpenError();
  EXPECT_NE(error.find("000004.png: missing frame: 2 of the 10 frames"), std::string::npos)
      << error;
}

TEST_F(SequenceTest, RejectsUnreadableFrame) {
  WriteValidSequence();
  Overwrite("depth/000002.png", "not a png");
  const std::string error = OpenError();
  EXPECT_NE(error.find("000002.png: not a readable image"), std::string::npos) << error;
}

TEST_F(SequenceTest, RejectsEightBitDepth) {
  WriteValidSequence();
  cv::imwrite(Path("depth/000000.png"), cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(7)));
  const std::string error = OpenError();
  EXPECT_NE(error.find("000000.png: depth must be a 16-bit single-channel PNG (got 8-bit"),
            std::string::npos)
      << error;
}

TEST_F(SequenceTest, RejectsWrongFrameSize) {
  WriteValidSequence();
  cv::imwrite(Path("depth/000001.png"), cv::Mat(kHeight + 1, kWidth, CV_16UC1, cv::Scalar(7)));
  const std::string error = OpenError();
  EXPECT_NE(error.find("000001.png: frame is 8x7, sequence.json says 8x6"), std::string::npos)
      << error;
}

TEST_F(SequenceTest, RejectsMalformedLandmarks) {
  WriteValidSequence();
  Overwrite(
      "landmarks.json",
      R"({"joints": ["head"], "frames": [{"index": 0, "positions": [[0,0,1], null], "confidence": [1, 0]}]})");
  const std::string error = OpenError();
  EXPECT_NE(error.find("landmarks.json: frame 0: 2 positions for 1 joints"), std::string::npos)
      << error;
}

TEST(FramePath, SubstitutesZeroPaddedIndex) {
  EXPECT_EQ(FramePath("seq", "depth/%06d.png", 42), "seq/depth/000042.png");
  EXPECT_EQ(FramePath("seq", "f%d.png", 1234567), "seq/f1234567.png");
}

TEST(SequenceInfo, CheckRejectsPatternWithoutIndex) {
  SequenceInfo info;
  info.frames = 1;
  info.depth_pattern = "depth/frame.png";
  EXPECT_THROW(info.Check("x/sequence.json"), InputError);
  info.depth_pattern = "depth/%06s.png";
  EXPECT_THROW(info.Check("x/sequence.json"), InputError);
}

}  // namespace
}  // namespace bodies
