// Runs `bodies import` as a user would: on files the test writes, and on ../shared/realdepth.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "io/sequence.h"
#include "testing/run_program.h"
#include "testing/shared_data.h"
#include "testing/temp_folder.h"

namespace {

namespace fs = std::filesystem;
using bodies::testing::TempFolder;

using CliRun = bodies::testing::ProgramRun;

// The built program with `args` (the folder is the caller's; stderr goes through RunProgram's).
CliRun RunBodies(const std::string& args, const TempFolder& /*folder*/) {
  return bodies::testing::RunProgram(std::string(BODIES_EXE " ") + args);
}

nlohmann::json ImportRecord(const std::string& sequence) {
  std::ifstream in(fs::path(sequence) / "sequence.json");
  return nlohmann::json::parse(in)["import"];
}

int Lines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

void WriteDepthFolder(const TempFolder& folder, int frames) {
  fs::create_directories(folder.path() / "d");
  for (int i = 0; i < frames; ++i) {
    const cv::Mat image(6, 8, CV_16UC1, cv::Scalar(1500 + i));
    ASSERT_TRUE(cv::imwrite(folder.File("d/" + std::to_string(i) + ".png"), image));
  }
}

TEST(ImportCli, PngFolderWithGivenIntrinsics) {
  TempFolder folder;
  WriteDepthFolder(folder, 3);
  const std::string out = folder.File("seq");
  const CliRun run = RunBodies("import png " + folder.File("d") + " --out " + out +
                                   " --intrinsics 7,7.5,3.5,2.5 --fps 15 --depth-scale 0.0005",
                               folder);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("imported 3 frames (8x6, 15 fps, depth only)"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("intrinsics (given): fx 7.00 fy 7.50 cx 3.50 cy 2.50"), std::string::npos)
      << run.out;
  bodies::SequenceReader reader(out);
  EXPECT_EQ(reader.num_frames(), 3);
  EXPECT_DOUBLE_EQ(reader.info().camera.fy, 7.5);
  EXPECT_DOUBLE_EQ(reader.info().depth_scale, 0.0005);
}

TEST(ImportCli, BadInputExitsTwoWithOneLineAndWritesNothing) {
  TempFolder folder;
  WriteDepthFolder(folder, 2);
  std::ofstream(folder.File("skeleton.txt")) << "0.1 0.2 2.0 1\n0.1 0.2\n";
  const std::string out = folder.File("seq");
  const std::string d = folder.File("d");
  const std::array<std::pair<std::string, std::string>, 5> cases = {{
      {"import bag " + d + " --out " + out, "FORMAT: unknown format 'bag'"},
      {"import png " + folder.File("none") + " --out " + out, "none: missing folder"},
      {"import png " + d + " --out " + out + " --intrinsics 1,2,x,4",
       "--intrinsics: '1,2,x,4' is not four numbers"},
      {"import png " + d + " --out " + out + " --skeleton " + folder.File("skeleton.txt") +
           " --skeleton-format msr20",
       "skeleton.txt:2: expected 4 finite numbers"},
      {"import raw " + d + " --out " + out, "0.png: raw depth file has"},
  }};
  for (const auto& [args, expected] : cases) {
    const CliRun run = RunBodies(args, folder);
    EXPECT_EQ(run.status, 2) << args;
    EXPECT_EQ(Lines(run.err), 1) << run.err;
    EXPECT_NE(run.err.find(expected), std::string::npos) << run.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  EXPECT_EQ(folder.Entries(), 2);  // d/ and skeleton.txt: no staging folder left behind
}

TEST(ImportCli, SharedRecordings) {
  BODIES_REQUIRE_SHARED(realdepth, "realdepth");
  BODIES_REQUIRE_SHARED(urfd, "realdepth/urfd_fall01_cam0");
  BODIES_REQUIRE_SHARED(skeltrack, "realdepth/skeltrack_upperbody");
  BODIES_REQUIRE_SHARED(five, "realdepth/pcl_five_people/five_people.pcd");
  TempFolder folder;

  // URFD: depth_mm = 6000 P / 65535 (its dataset page).
  const std::string fall = folder.File("urfd");
  CliRun run =
      RunBodies("import png " + urfd + " --out " + fall + " --depth-scale 9.155413e-05", folder);
  ASSERT_EQ(run.status, 0) << run.err;
  bodies::SequenceReader urfd_seq(fall);
  EXPECT_EQ(urfd_seq.num_frames(), 98);
  bodies::Image<std::uint16_t> depth;
  urfd_seq.ReadDepth(97, depth);
  int valid = 0;
  double max_m = 0;
  for (std::size_t i = 0; i < depth.size(); ++i) {
    if (depth.data()[i] == 0) continue;
    ++valid;
    max_m = std::max(max_m, depth.data()[i] * urfd_seq.info().depth_scale);
  }
  EXPECT_GT(valid, 240000);  // README: 240224-285315 valid pixels, depth 560-5966 mm
  EXPECT_LT(max_m, 6.0);
  EXPECT_GT(max_m, 5.0);

  run = RunBodies("import raw " + skeltrack + " --out " + folder.File("skeltrack"), folder);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("imported 12 frames (640x480"), std::string::npos) << run.out;

  run = RunBodies("import pcd " + five + " --out " + folder.File("five"), folder);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("depth + rgb"), std::string::npos) << run.out;
  const nlohmann::json k = ImportRecord(folder.File("five"))["estimated_intrinsics"];
  EXPECT_NEAR(k["fx"].get<double>(), 525, 0.5);
  EXPECT_NEAR(k["cx"].get<double>(), 319.5, 0.5);
  EXPECT_NEAR(k["cy"].get<double>(), 239.5, 0.5);

  const std::string msr = realdepth + "/msr_action3d_a01_s01_e01";
  run = RunBodies("import png " + msr + "/depth --out " + folder.File("msr") + " --fps 15" +
                      " --skeleton " + msr + "/a01_s01_e01_skeleton3D.txt --skeleton-format msr20",
                  folder);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("imported 54 frames (160x240"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("x not mirrored"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("sides as labelled"), std::string::npos) << run.out;
  const nlohmann::json skeleton = ImportRecord(folder.File("msr"))["skeleton"];
  EXPECT_FALSE(skeleton["mirror_x"].get<bool>());
  EXPECT_FALSE(skeleton["swap_sides"].get<bool>());
}

}  // namespace
