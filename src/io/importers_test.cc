#include "io/importers.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "io/sequence.h"
#include "testing/input_error.h"
#include "testing/shared_data.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;
using testing::TempFolder;

using testing::ErrorOf;

// A 16-bit depth PNG whose pixel (x, y) holds base + 10 x + y.
void WriteDepthPng(const std::string& path, int width, int height, int base) {
  cv::Mat image(height, width, CV_16UC1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      image.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(base + 10 * x + y);
  ASSERT_TRUE(cv::imwrite(path, image));
}

void WriteColourPng(const std::string& path, int width, int height, std::uint8_t red) {
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(30, 20, red));  // OpenCV order: B G R
  ASSERT_TRUE(cv::imwrite(path, image));
}

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(ImportPng, WritesEveryFrameWithTheGivenScaleAndColour) {
  TempFolder folder;
  fs::create_directories(folder.path() / "d");
  fs::create_directories(folder.path() / "c");
  for (int i = 0; i < 3; ++i) {
    WriteDepthPng(folder.File("d/" + std::to_string(10 - i) + "_depth.png"), 8, 6, 1000 * (i + 1));
    WriteColourPng(folder.File("c/c" + std::to_string(i) + ".png"), 8, 6,
                   static_cast<std::uint8_t>(100 + i));
  }
  ImportOptions options;
  options.format = ImportFormat::kPng;
  options.source = folder.File("d");
  options.rgb_folder = folder.File("c");
  options.depth_scale = 0.002;
  const std::string out = folder.File("seq");
  const ImportSummary summary = ImportSequence(options, out);
  EXPECT_EQ(summary.info.frames, 3);
  EXPECT_EQ(summary.intrinsics_from, "default");
  // Kinect v1's 570.3 px at 480 rows, scaled to 6 rows; the image centre.
  EXPECT_NEAR(summary.info.camera.fx, 570.3 * 6 / 480, 1e-9);
  EXPECT_NEAR(summary.info.camera.cx, 3.5, 1e-12);
  SequenceReader reader(out);
  EXPECT_EQ(reader.num_frames(), 3);
  EXPECT_DOUBLE_EQ(reader.info().depth_scale, 0.002);
  EXPECT_DOUBLE_EQ(reader.info().fps, 30.0);
  Image<std::uint16_t> depth;
  Image<Rgb8> rgb;
  // Sorted by name: "10_depth" < "8_depth" < "9_depth", so frame 0 is the first written (base
  // 1000).
  reader.ReadDepth(0, depth);
  EXPECT_EQ(depth(3, 2), 1000 + 32);
  reader.ReadDepth(1, depth);
  EXPECT_EQ(depth(0, 0), 3000);
  reader.ReadRgb(2, rgb);
  EXPECT_EQ(rgb(1, 1), (Rgb8{102, 20, 30}));
  EXPECT_EQ(ReadJson(fs::path(out) / "sequence.json")["import"]["format"], "png");
}

TEST(ImportTum, PairsNearestRgbWithin20msAndDropsTheRest) {
  TempFolder folder;
  fs::create_directories(folder.path() / "depth");
  fs::create_directories(folder.path() / "rgb");
  std::ofstream depth_list(folder.File("depth.txt"));
  depth_list << "# depth maps\n# file: 'x.bag'\n# timestamp filename\n";
  const double depth_times[] = {10.0, 10.0333, 10.0667, 10.1, 10.1333};
  for (int i = 0; i < 5; ++i) {
    const std::string name = "depth/" + std::to_string(i) + ".png";
    WriteDepthPng(folder.File(name), 4, 3, 5000 + i);
    depth_list << std::fixed << depth_times[i] << " " << name << "\n";
  }
  depth_list.close();
  std::ofstream rgb_list(folder.File("rgb.txt"));
  rgb_list << "# color images\n";
  // Partners for depth 0 (5 ms), 1 (7 ms) and 4 (-3 ms); depth 2 and 3 are > 20 ms from any.
  const double rgb_times[] = {10.005, 10.0403, 10.1303};
  for (int i = 0; i < 3; ++i) {
    const std::string name = "rgb/" + std::to_string(i) + ".png";
    WriteColourPng(folder.File(name), 4, 3, static_cast<std::uint8_t>(50 * i));
    rgb_list << std::fixed << rgb_times[i] << " " << name << "\n";
  }
  rgb_list.close();
  ImportOptions options;
  options.format = ImportFormat::kTum;
  options.source = folder.path().string();
  const ImportSummary summary = ImportSequence(options, folder.File("seq"));
  EXPECT_EQ(summary.info.frames, 3);
  EXPECT_EQ(summary.dropped_frames, 2);
  EXPECT_EQ(summary.source_frames, 5);
  EXPECT_DOUBLE_EQ(summary.info.depth_scale, 1.0 / 5000);
  EXPECT_DOUBLE_EQ(summary.info.camera.fx, 525.0);
  // Kept steps 33.3 ms and 100 ms: the median (the upper of two) is 100 ms.
  EXPECT_NEAR(summary.info.fps, 1 / 0.1, 1e-6);
  SequenceReader reader(folder.File("seq"));
  Image<std::uint16_t> depth;
  Image<Rgb8> rgb;
  reader.ReadDepth(2, depth);
  EXPECT_EQ(depth(0, 0), 5004);
  reader.ReadRgb(2, rgb);
  EXPECT_EQ(rgb(0, 0)[0], 100);

  std::ofstream(folder.File("depth.txt"), std::ios::app) << "10.2\n";
  const std::string message = ErrorOf([&] { ImportSequence(options, folder.File("seq2")); });
  EXPECT_NE(message.find("depth.txt:9: expected \"timestamp filename\""), std::string::npos)
      << message;
  EXPECT_FALSE(fs::exists(folder.File("seq2")));
}

TEST(ImportRaw, ReadsLibfreenectDumpsFromAFolder) {
  TempFolder folder;
  fs::create_directories(folder.path() / "raw");
  for (int i = 0; i < 2; ++i) {
    std::string bytes(640 * 480 * 2, '\0');
    bytes[2 * (640 * 10 + 20)] = static_cast<char>(0xD2);  // 1234 = 0x04D2 at (20, 10)
    bytes[2 * (640 * 10 + 20) + 1] = static_cast<char>(0x04 + i);
    std::ofstream(folder.File("raw/depth-data-" + std::to_string(i)), std::ios::binary) << bytes;
  }
  ImportOptions options;
  options.format = ImportFormat::kRaw;
  options.source = folder.File("raw");
  const ImportSummary summary = ImportSequence(options, folder.File("seq"));
  EXPECT_EQ(summary.info.frames, 2);
  EXPECT_DOUBLE_EQ(summary.info.depth_scale, 0.001);
  SequenceReader reader(folder.File("seq"));
  Image<std::uint16_t> depth;
  reader.ReadDepth(1, depth);
  EXPECT_EQ(depth(20, 10), 1234 + 256);
  EXPECT_EQ(depth(21, 10), 0);
}

TEST(ImportPcd, EstimatesIntrinsicsAndWritesDepthInMillimetres) {
  TempFolder folder;
  PointCloud cloud;
  cloud.width = 40;
  cloud.height = 30;
  for (int v = 0; v < 30; ++v) {
    for (int u = 0; u < 40; ++u) {
      const double z = 1.5 + 0.01 * u;
      cloud.points.push_back(u == 5 ? Eigen::Vector3f::Constant(NAN)
                                    : Eigen::Vector3f(static_cast<float>((u - 19.5) * z / 60),
                                                      static_cast<float>((v - 14.5) * z / 61),
                                                      static_cast<float>(z)));
      cloud.colours.push_back({static_cast<std::uint8_t>(u), 7, 9});
    }
  }
  WritePcd(folder.File("cloud.pcd"), cloud, PcdEncoding::kBinaryCompressed);
  ImportOptions options;
  options.format = ImportFormat::kPcd;
  options.source = folder.File("cloud.pcd");
  const ImportSummary summary = ImportSequence(options, folder.File("seq"));
  ASSERT_TRUE(summary.estimated);
  EXPECT_EQ(summary.intrinsics_from, "estimated");
  EXPECT_NEAR(summary.info.camera.fx, 60, 1e-3);
  EXPECT_NEAR(summary.info.camera.fy, 61, 1e-3);
  EXPECT_NEAR(summary.info.camera.cx, 19.5, 1e-3);
  EXPECT_NEAR(summary.info.camera.cy, 14.5, 1e-3);
  SequenceReader reader(folder.File("seq"));
  ASSERT_TRUE(reader.info().has_rgb());
  EXPECT_NEAR(reader.info().camera.fx, 60, 1e-3);
  Image<std::uint16_t> depth;
  Image<Rgb8> rgb;
  reader.ReadDepth(0, depth);
  reader.ReadRgb(0, rgb);
  EXPECT_EQ(depth(10, 3), 1600);
  EXPECT_EQ(depth(5, 3), 0);
  EXPECT_EQ(rgb(12, 3), (Rgb8{12, 7, 9}));
  const nlohmann::json record = ReadJson(fs::path(folder.File("seq")) / "sequence.json")["import"];
  EXPECT_EQ(record["intrinsics_from"], "estimated");
  EXPECT_NEAR(record["estimated_intrinsics"]["fx"].get<double>(), 60, 1e-3);
  EXPECT_EQ(record["estimated_intrinsics"]["points"].get<int>(), 39 * 30);  // column 5 missing
}

// A nite15 (CAD-60) line for one frame with every joint at (x, y, z) mm.
std::string Cad60Line(int frame, double x, double y, double z) {
  std::ostringstream line;
  line << frame << ",";
  for (int k = 0; k < 15; ++k) {
    if (k < 11) line << "1,0,0,0,1,0,0,0,1,1,";
    line << x << "," << y << "," << z << ",1,";
  }
  return line.str();
}

TEST(ImportSkeleton, UsesTheShorterCountWarnsAndRecordsTheConvention) {
  TempFolder folder;
  fs::create_directories(folder.path() / "d");
  for (int i = 0; i < 3; ++i)
    WriteDepthPng(folder.File("d/" + std::to_string(i) + ".png"), 8, 6, 2000);
  std::ofstream(folder.File("skeleton.txt")) << Cad60Line(1, 10, 20, 2000) << "\n"
                                             << Cad60Line(2, 10, 20, 2000) << "\nEND\n";
  ImportOptions options;
  options.format = ImportFormat::kPng;
  options.source = folder.File("d");
  options.skeleton = folder.File("skeleton.txt");
  options.skeleton_format = SkeletonFormat::kNite15;
  const ImportSummary summary = ImportSequence(options, folder.File("seq"));
  EXPECT_EQ(summary.info.frames, 2);
  EXPECT_EQ(summary.skeleton_frames, 2);
  ASSERT_FALSE(summary.warnings.empty());
  EXPECT_NE(summary.warnings[0].find("2 skeleton frames for 3 depth frames: using the first 2"),
            std::string::npos);
  ASSERT_TRUE(summary.convention);
  SequenceReader reader(folder.File("seq"));
  ASSERT_EQ(reader.landmarks().frames.size(), 2u);
  const int head = reader.landmarks().FindJoint("head");
  ASSERT_GE(head, 0);
  // y up in the file, down in the camera frame; mm to m.
  const auto& position = reader.landmarks().frames[1].positions[static_cast<std::size_t>(head)];
  ASSERT_TRUE(position);
  EXPECT_NEAR(position->y(), -0.020, 1e-9);
  EXPECT_NEAR(position->z(), 2.0, 1e-9);
  const nlohmann::json record = ReadJson(fs::path(folder.File("seq")) / "sequence.json")["import"];
  EXPECT_EQ(record["skeleton"]["format"], "nite15");
  EXPECT_EQ(record["skeleton"]["mirror_x"].get<bool>(), summary.convention->mirror_x);
}

TEST(ImportErrors, BadInputNamesTheFileAndWritesNothing) {
  TempFolder folder;
  ImportOptions options;
  options.format = ImportFormat::kPng;
  options.source = folder.File("absent");
  const std::string out = folder.File("seq");
  EXPECT_NE(ErrorOf([&] { ImportSequence(options, out); }).find("absent: missing folder"),
            std::string::npos);

  fs::create_directories(folder.path() / "d");
  WriteDepthPng(folder.File("d/0.png"), 8, 6, 100);
  WriteDepthPng(folder.File("d/1.png"), 8, 6, 100);
  WriteDepthPng(folder.File("d/2.png"), 9, 6, 100);
  options.source = folder.File("d");
  const std::string size = ErrorOf([&] { ImportSequence(options, out); });
  EXPECT_NE(size.find("2.png: frame is 9x6, the first frame 8x6"), std::string::npos) << size;
  WriteColourPng(folder.File("d/2.png"), 8, 6, 1);
  const std::string colour = ErrorOf([&] { ImportSequence(options, out); });
  EXPECT_NE(colour.find("2.png: not a 16-bit single-channel image"), std::string::npos) << colour;
  // Nothing of the output, and no staging folder, is left beside the inputs.
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(folder.Entries(), 1);

  EXPECT_NE(
      ErrorOf([] { ParseImportFormat("bag", "FORMAT"); }).find("FORMAT: unknown format 'bag'"),
      std::string::npos);
  EXPECT_NE(ErrorOf([] {
              ParseIntrinsics("525,525,319.5", "--intrinsics");
            }).find("'525,525,319.5' is not four numbers fx,fy,cx,cy"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseIntrinsics("525,-1,3,4", "--intrinsics"); }).find("positive"),
            std::string::npos);
  const std::array<double, 4> k = ParseIntrinsics("525,526.5,319.5,239.5", "--intrinsics");
  EXPECT_EQ(k[1], 526.5);
  EXPECT_EQ(k[3], 239.5);
}

TEST(ImportShared, UrfdFallScaleAndMsrSkeletonCamera) {
  BODIES_REQUIRE_SHARED(msr, "realdepth/msr_action3d_a01_s01_e01");
  TempFolder folder;
  ImportOptions options;
  options.format = ImportFormat::kPng;
  options.source = msr + "/depth";
  options.skeleton = msr + "/a01_s01_e01_skeleton3D.txt";
  options.skeleton_format = SkeletonFormat::kMsr20;
  options.fps = 15;
  const ImportSummary summary = ImportSequence(options, folder.File("msr"));
  EXPECT_EQ(summary.info.frames, 54);
  EXPECT_EQ(summary.intrinsics_from, "fitted to the skeleton");
  ASSERT_TRUE(summary.convention);
  // realdepth.h: on this recording the fitted camera needs no x mirror and the file's sides are
  // the person's; the depth-based detection agrees with FitCameraToSkeleton.
  EXPECT_FALSE(summary.convention->mirror_x);
  EXPECT_FALSE(summary.convention->swap_sides);
  EXPECT_EQ(summary.convention->mirror_x, summary.skeleton_fit->mirror_x);
  // 96 % of the confident joints land on the person unmirrored, 29 % mirrored; the person faces
  // the camera in the 42 frames with both shoulders and hips confident.
  EXPECT_GT(summary.convention->on_depth_unmirrored, 0.9);
  EXPECT_LT(summary.convention->on_depth_mirrored, 0.4);
  EXPECT_EQ(summary.convention->frames_facing_camera, 42);
  EXPECT_EQ(summary.convention->frames_facing_away, 0);
  SequenceReader reader(folder.File("msr"));
  EXPECT_EQ(reader.landmarks().frames.size(), 54u);
}

}  // namespace
}  // namespace bodies
