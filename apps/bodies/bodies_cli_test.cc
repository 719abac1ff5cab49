// Runs the `bodies` program as a user would and checks its output, files and exit status.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "testing/shared_data.h"

namespace {

struct CliRun {
  int status = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

CliRun RunBodies(const std::string& args) {
  const auto dir = std::filesystem::temp_directory_path() / "bodies_cli_test";
  std::filesystem::create_directories(dir);
  // One file per process: CTest runs the tests of this binary in parallel processes.
  const std::string err_file = (dir / ("stderr" + std::to_string(::getpid()) + ".txt")).string();
  const std::string command = std::string(BODIES_EXE) + " " + args + " 2>" + err_file;
  CliRun run;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    run.out.append(buffer.data(), n);
  const int raw = pclose(pipe);
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(err_file);
  run.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return run;
}

std::filesystem::path TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("bodies_cli_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(BodiesCli, ModelInfoOfDefaultPrintsSizesAndBlendshapes) {
  const CliRun run = RunBodies("model info --model default");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_GE(j["vertices"].get<int>(), 8000);
  EXPECT_LE(j["vertices"].get<int>(), 15000);
  EXPECT_GT(j["triangles"].get<int>(), 0);
  EXPECT_GE(j["joints"].get<int>(), 15);
  EXPECT_GE(j["blendshapes"].size(), 12u);
  EXPECT_GT(j["height_cm"].get<double>(), 160.0);
  EXPECT_LT(j["height_cm"].get<double>(), 185.0);
}

TEST(BodiesCli, ModelInfoOfMakeHuman) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  const CliRun run = RunBodies("model info --model makehuman:" + dir + " --basis macro+measure");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["vertices"].get<int>(), 13380);
  EXPECT_EQ(j["triangles"].get<int>(), 26756);
  EXPECT_EQ(j["blendshapes"].size(), 30u);
  EXPECT_NEAR(j["height_cm"].get<double>(), 165.9, 0.2);
}

TEST(BodiesCli, ExportWritesEachFormat) {
  const auto dir = TempDir("export");
  for (const std::string ext : {".obj", ".ply", ".glb"}) {
    const auto out = dir / ("body" + ext);
    const CliRun run =
        RunBodies("model export --model default --shape height-max=0.5 --out " + out.string());
    ASSERT_EQ(run.status, 0) << ext << ": " << run.err;
    EXPECT_GT(std::filesystem::file_size(out), 10000u) << ext;
  }
}

TEST(BodiesCli, ExportWithPoseFile) {
  const auto dir = TempDir("pose");
  const CliRun info = RunBodies("model info --model default");
  ASSERT_EQ(info.status, 0);
  const int pose_size = nlohmann::json::parse(info.out)["pose_size"].get<int>();
  nlohmann::json pose = nlohmann::json::array();
  for (int i = 0; i < pose_size; ++i) pose.push_back(i >= 6 ? 0.2 : 0.0);
  std::ofstream(dir / "pose.json") << nlohmann::json{{"pose", pose}}.dump();
  const CliRun run = RunBodies("model export --pose " + (dir / "pose.json").string() + " --out " +
                               (dir / "posed.obj").string());
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "posed.obj"));
  std::ofstream(dir / "short.json") << "[0, 1, 2]";
  const CliRun bad = RunBodies("model export --pose " + (dir / "short.json").string() + " --out " +
                               (dir / "bad.obj").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("short.json"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.obj"));
}

TEST(BodiesCli, MeasurePrintsMeasurementsOfDefault) {
  const CliRun run = RunBodies("measure --model default");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto m = nlohmann::json::parse(run.out)["measurements_cm"];
  for (const char* key : {"upper_arm", "thigh", "chest", "waist", "hips", "height"}) {
    ASSERT_TRUE(m.contains(key)) << key;
    EXPECT_GT(m[key].get<double>(), 20.0) << key;
  }
}

TEST(BodiesCli, BadInputExitsTwoWithOneLineNamingTheProblem) {
  const auto dir = TempDir("bad");
  struct Case {
    std::string args;
    std::string mentions;
  };
  const Case cases[] = {
      {"model info --model nonsense", "nonsense"},
      {"model info --model makehuman:/nonexistent/mh", "/nonexistent/mh"},
      {"model export --shape no-such-shape=0.5 --out " + (dir / "a.obj").string(), "no-such-shape"},
      {"model export --shape height-max=1.5 --out " + (dir / "a.obj").string(), "height-max"},
      {"model export --out /nonexistent/folder/a.obj", "/nonexistent/folder/a.obj"},
      {"model export --out " + (dir / "a.xyz").string(), "a.xyz"},
      {"no-such-command", ""},
  };
  for (const Case& c : cases) {
    const CliRun run = RunBodies(c.args);
    EXPECT_EQ(run.status, 2) << c.args << "\n" << run.err;
    EXPECT_NE(run.err.find(c.mentions), std::string::npos) << c.args << "\n" << run.err;
    if (!c.mentions.empty()) {
      EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << c.args << "\n" << run.err;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "a.obj"));
}

TEST(BodiesCli, SimulateWritesASequenceAndRejectsBadOptions) {
  const auto dir = TempDir("simulate");
  const CliRun run =
      RunBodies("simulate --out " + (dir / "seq").string() + " --frames 2 --no-rgb --seed 3");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "seq" / "depth" / "000001.png"));
  EXPECT_FALSE(std::filesystem::exists(dir / "seq" / "rgb"));
  EXPECT_TRUE(std::filesystem::exists(dir / "seq" / "gt" / "gt.json"));
  for (const std::string bad :
       {"--noise bogus", "--motion bvh:/nonexistent/clip.bvh", "--frames 0", "--subject nobody"}) {
    const CliRun b = RunBodies("simulate --out " + (dir / "bad").string() + " " + bad);
    EXPECT_EQ(b.status, 2) << bad << "\n" << b.err;
    EXPECT_EQ(std::count(b.err.begin(), b.err.end(), '\n'), 1) << bad << "\n" << b.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "bad")) << bad;
  }
}

TEST(BodiesCli, DemoRunsWithNothingDownloaded) {
  const auto dir = TempDir("demo");
  const CliRun run = RunBodies("demo --frames 3 --out " + (dir / "demo").string());
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("waist"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("Tracked 3 frames"), std::string::npos) << run.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "demo" / "sequence" / "gt" / "gt.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "demo" / "subject.glb"));
}

TEST(BodiesCli, FitTrackOnlyWritesResultJson) {
  const auto dir = TempDir("fit");
  const std::string seq = (dir / "seq").string();
  ASSERT_EQ(RunBodies("simulate --out " + seq + " --frames 3 --no-rgb --seed 4").status, 0);
  const CliRun run =
      RunBodies("fit " + seq + " --out " + (dir / "result").string() + " --track-only");
  ASSERT_EQ(run.status, 0) << run.err;
  std::ifstream in(dir / "result" / "result.json");
  const auto result = nlohmann::json::parse(in);
  EXPECT_EQ(result["format"], "bodies-result/1");
  ASSERT_EQ(result["frames"].size(), 3u);
  EXPECT_EQ(result["frames"][0]["joints_camera"].size(), 15u);
  EXPECT_GT(result["frames"][0]["overlap"].get<double>(), 0.45);
  EXPECT_GT(result["fps"].get<double>(), 0.0);
  const CliRun shape_fit = RunBodies("fit " + seq + " --out " + (dir / "r2").string());
  EXPECT_EQ(shape_fit.status, 2) << shape_fit.err;
  const CliRun missing =
      RunBodies("fit /nonexistent/seq --out " + (dir / "r3").string() + " --track-only");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("/nonexistent/seq"), std::string::npos) << missing.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "r3" / "result.json"));
}

}  // namespace
