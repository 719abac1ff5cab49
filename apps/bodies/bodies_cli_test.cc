// Runs the `bodies` program as a user would and checks its output, files and exit status.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "apps/bodies/cli_test_support.h"
#include "testing/run_program.h"
#include "testing/shared_data.h"

namespace {

using CliRun = bodies::testing::ProgramRun;

CliRun RunBodies(const std::string& args) {
  return bodies::testing::RunProgram(std::string(BODIES_EXE " ") + args);
}

// A folder for one test, under a root that mkdtemp made for this run (two runs on one machine
// never share it), removed with the root when the test program ends.
std::filesystem::path TempDir(const std::string& name) {
  static const bodies::testing::UniqueFolder root;
  const auto dir = root.path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The vertices of an OBJ file ("v x y z" lines), x y z after each other.
std::vector<double> ObjVertices(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<double> xyz;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream fields(line.substr(2));
    double x = 0, y = 0, z = 0;
    fields >> x >> y >> z;
    xyz.insert(xyz.end(), {x, y, z});
  }
  return xyz;
}

// The vertical extent (y, metres) of OBJ vertices.
double HeightOf(const std::vector<double>& xyz) {
  double low = 1e9, high = -1e9;
  for (std::size_t i = 1; i < xyz.size(); i += 3) {
    low = std::min(low, xyz[i]);
    high = std::max(high, xyz[i]);
  }
  return high - low;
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

// Each format holds the model's vertices, and the shape weight is applied: the exported body is
// as tall as `measure` says the shaped body is, and taller than the mean.
TEST(BodiesCli, ExportWritesEachFormatWithTheShapeApplied) {
  const auto dir = TempDir("export");
  const CliRun info = RunBodies("model info --model default");
  ASSERT_EQ(info.status, 0) << info.err;
  const int vertices = nlohmann::json::parse(info.out)["vertices"].get<int>();
  for (const std::string ext : {".obj", ".ply", ".glb"}) {
    const auto out = dir / ("body" + ext);
    const CliRun run =
        RunBodies("model export --model default --shape height-max=0.5 --out " + out.string());
    ASSERT_EQ(run.status, 0) << ext << ": " << run.err;
  }
  const std::string ply = bodies::testing::ReadText(dir / "body.ply");
  EXPECT_NE(ply.find("element vertex " + std::to_string(vertices) + "\n"), std::string::npos);
  EXPECT_EQ(bodies::testing::ReadText(dir / "body.glb").substr(0, 4), "glTF");
  const std::vector<double> shaped = ObjVertices(dir / "body.obj");
  ASSERT_EQ(shaped.size(), 3u * static_cast<std::size_t>(vertices));
  ASSERT_EQ(RunBodies("model export --model default --out " + (dir / "mean.obj").string()).status,
            0);
  const CliRun measured = RunBodies("measure --model default --shape height-max=0.5");
  ASSERT_EQ(measured.status, 0) << measured.err;
  const double height_cm =
      nlohmann::json::parse(measured.out)["measurements_cm"]["height"].get<double>();
  EXPECT_NEAR(100 * HeightOf(shaped), height_cm, 0.1);
  EXPECT_GT(HeightOf(shaped), HeightOf(ObjVertices(dir / "mean.obj")) + 0.02);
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
  ASSERT_EQ(run.status, 0) << run.err;
  ASSERT_EQ(RunBodies("model export --out " + (dir / "rest.obj").string()).status, 0);
  // The pose moves the mesh: every joint bent by 0.2 rad carries the hands and feet decimetres
  // away, the same vertices in the same order.
  const std::vector<double> posed = ObjVertices(dir / "posed.obj");
  const std::vector<double> rest = ObjVertices(dir / "rest.obj");
  ASSERT_EQ(posed.size(), rest.size());
  ASSERT_FALSE(rest.empty());
  double largest_m = 0;
  for (std::size_t i = 0; i < rest.size(); i += 3)
    largest_m = std::max(largest_m, std::hypot(posed[i] - rest[i], posed[i + 1] - rest[i + 1],
                                               posed[i + 2] - rest[i + 2]));
  EXPECT_GT(largest_m, 0.1);
  std::ofstream(dir / "short.json") << "[0, 1, 2]";
  const CliRun bad = RunBodies("model export --pose " + (dir / "short.json").string() + " --out " +
                               (dir / "bad.obj").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("short.json"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.obj"));
}

// The embedded default's mean body, measured: the values the model generator and the
// measurement definitions give today (default_model_test checks they are plausible for an
// adult), to 0.05 cm; a change to either shows here. The height agrees with `model info`.
TEST(BodiesCli, MeasurePrintsTheKnownMeasurementsOfTheDefault) {
  const CliRun run = RunBodies("measure --model default");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto m = nlohmann::json::parse(run.out)["measurements_cm"];
  const std::pair<const char*, double> known[] = {{"chest", 92.99},     {"height", 169.99},
                                                  {"hips", 96.07},      {"thigh", 53.63},
                                                  {"upper_arm", 29.72}, {"waist", 80.50}};
  for (const auto& [key, cm] : known) {
    ASSERT_TRUE(m.contains(key)) << key;
    EXPECT_NEAR(m[key].get<double>(), cm, 0.05) << key;
  }
  const CliRun info = RunBodies("model info --model default");
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_NEAR(nlohmann::json::parse(info.out)["height_cm"].get<double>(), m["height"].get<double>(),
              0.05);
}

// Each --shape sets one weight; repeated, they all apply (a measured subject has many).
TEST(BodiesCli, MeasureTakesSeveralShapeWeights) {
  auto measure = [](const std::string& shapes) {
    const CliRun run = RunBodies("measure --model default" + shapes);
    EXPECT_EQ(run.status, 0) << shapes << ": " << run.err;
    return run.status == 0 ? nlohmann::json::parse(run.out)["measurements_cm"] : nlohmann::json();
  };
  const auto mean = measure("");
  const auto tall = measure(" --shape height-max=1");
  const auto both = measure(" --shape height-max=1 --shape measure-waist-circ-incr=1");
  ASSERT_FALSE(mean.is_null() || tall.is_null() || both.is_null());
  EXPECT_GT(tall["height"].get<double>(), mean["height"].get<double>() + 5);
  EXPECT_NEAR(both["height"].get<double>(), tall["height"].get<double>(), 1.0);
  EXPECT_GT(both["waist"].get<double>(), tall["waist"].get<double>() + 2);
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
      {"no-such-command", "no-such-command"},
  };
  for (const Case& c : cases) {
    const CliRun run = RunBodies(c.args);
    EXPECT_EQ(run.status, 2) << c.args << "\n" << run.err;
    EXPECT_NE(run.err.find(c.mentions), std::string::npos) << c.args << "\n" << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << c.args << "\n" << run.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "a.obj"));
}

TEST(BodiesCli, SimulateWritesASequenceAndRejectsBadOptions) {
  const auto dir = TempDir("simulate");
  const CliRun run =
      RunBodies("simulate --out " + (dir / "seq").string() + " --frames 2 --no-rgb --seed 3");
  ASSERT_EQ(run.status, 0) << run.err;
  // A 16-bit depth frame of sequence.json's size whose centre (the person, 2.3-2.7 m away in
  // front of the wall) is in the sensor's range; gt.json has a frame for each.
  const auto info = bodies::testing::ReadJson(dir / "seq" / "sequence.json");
  EXPECT_EQ(info["frames"].get<int>(), 2);
  const cv::Mat depth =
      cv::imread((dir / "seq" / "depth" / "000001.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1);
  EXPECT_EQ(depth.cols, info["width"].get<int>());
  EXPECT_EQ(depth.rows, info["height"].get<int>());
  const double centre_m =
      depth.at<std::uint16_t>(depth.rows / 2, depth.cols / 2) * info["depth_scale"].get<double>();
  EXPECT_GT(centre_m, 1.5);
  EXPECT_LT(centre_m, 3.5);
  EXPECT_FALSE(std::filesystem::exists(dir / "seq" / "rgb"));
  EXPECT_EQ(bodies::testing::ReadJson(dir / "seq" / "gt" / "gt.json")["frames"].size(), 2u);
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
  const CliRun run = RunBodies("demo --frames 6 --out " + (dir / "demo").string());
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("error (cm)"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("waist"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("Tracking: 3D error"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("frames/s end to end"), std::string::npos) << run.out;
  for (const char* file : {"sequence/gt/gt.json", "subject.glb", "result/result.json",
                           "result/body.glb", "result/texture.png", "eval.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / "demo" / file)) << file;
  std::ifstream in(dir / "demo" / "eval.json");
  const auto eval = nlohmann::json::parse(in);
  EXPECT_EQ(eval["sequences"][0]["measurements_cm"].size(), 6u);
}

TEST(BodiesCli, FitTrackOnlyWritesResultJson) {
  const auto dir = TempDir("fit");
  const std::string seq = (dir / "seq").string();
  // A walk: the default turn, squeezed into 3 frames, turns 120 degrees a frame, and frame 1
  // is then tracked 45 cm off (docs/2026-12-20-reliability.md).
  ASSERT_EQ(
      RunBodies("simulate --out " + seq + " --frames 3 --no-rgb --seed 4 --motion walk").status, 0);
  const CliRun run =
      RunBodies("fit " + seq + " --out " + (dir / "result").string() + " --track-only");
  ASSERT_EQ(run.status, 0) << run.err;
  std::ifstream in(dir / "result" / "result.json");
  const auto result = nlohmann::json::parse(in);
  EXPECT_EQ(result["format"], "bodies-result/1");
  ASSERT_EQ(result["frames"].size(), 3u);
  EXPECT_EQ(result["frames"][0]["joints_camera"].size(), 15u);
  EXPECT_GT(result["frames"][0]["overlap"].get<double>(), 0.45);
  // The joints are tracked: within 3 cm of the truth on average (measured 0.5-0.7 cm).
  const auto gt = bodies::testing::ReadJson(dir / "seq" / "gt" / "gt.json");
  for (std::size_t f = 0; f < 3; ++f) {
    double sum_m = 0;
    for (const auto& [name, p] : result["frames"][f]["joints_camera"].items()) {
      const auto& t = gt["frames"][f]["joints_camera"][name];
      sum_m += std::hypot(p[0].get<double>() - t[0].get<double>(),
                          p[1].get<double>() - t[1].get<double>(),
                          p[2].get<double>() - t[2].get<double>());
    }
    EXPECT_LT(sum_m / 15, 0.03) << "frame " << f;
  }
  EXPECT_GT(result["fps"].get<double>(), 0.0);
  EXPECT_FALSE(result["frames"][0]["used_for_shape"].get<bool>());
  // Every frame of the person standing in view is theirs: tracked, none lost or found again.
  for (const auto& frame : result["frames"]) {
    EXPECT_TRUE(frame["tracked"].get<bool>());
    EXPECT_FALSE(frame["reacquired"].get<bool>());
  }
  EXPECT_EQ(result["frames_not_tracked"], 0);
  // Each frame's times (ms): the stages within tracking, and reading, tracking and modelling
  // within the whole frame; their distribution in timings_ms.frame.
  std::vector<double> totals;
  for (const auto& frame : result["frames"]) {
    const auto& ms = frame["ms"];
    const double tracking = ms["tracking"].get<double>();
    EXPECT_GT(ms["read"].get<double>(), 0.0);
    EXPECT_GT(ms["preprocess"].get<double>(), 0.0);
    EXPECT_GT(ms["solve"].get<double>(), 0.0);
    EXPECT_GE(ms["modeling"].get<double>(), 0.0);
    EXPECT_LE(ms["preprocess"].get<double>() + ms["ik"].get<double>() +
                  ms["correspondences"].get<double>() + ms["solve"].get<double>(),
              tracking * (1 + 1e-9));
    EXPECT_LE(ms["read"].get<double>() + tracking + ms["modeling"].get<double>(),
              ms["total"].get<double>());
    totals.push_back(ms["total"].get<double>());
  }
  const auto& distribution = result["timings_ms"]["frame"];
  EXPECT_DOUBLE_EQ(distribution["max"].get<double>(),
                   *std::max_element(totals.begin(), totals.end()));
  EXPECT_GE(distribution["max"].get<double>(), distribution["p99"].get<double>());
  EXPECT_GE(distribution["p99"].get<double>(), distribution["p50"].get<double>());
  EXPECT_GE(distribution["p50"].get<double>(), *std::min_element(totals.begin(), totals.end()));
  const CliRun missing =
      RunBodies("fit /nonexistent/seq --out " + (dir / "r3").string() + " --track-only");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("/nonexistent/seq"), std::string::npos) << missing.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "r3" / "result.json"));
}

TEST(BodiesCli, FitWritesEveryOutputOfAScan) {
  const auto dir = TempDir("fit_all");
  const std::string seq = (dir / "seq").string();
  ASSERT_EQ(RunBodies("simulate --out " + seq + " --frames 8 --seed 4").status, 0);
  const auto out = dir / "result";
  const CliRun run = RunBodies("fit " + seq + " --out " + out.string() + " --overlays 2");
  ASSERT_EQ(run.status, 0) << run.err;
  for (const char* file : {"result.json", "body_rest.obj", "body.glb", "motion.bvh", "tags.svg",
                           "texture.png", "body_textured.obj", "body_textured.mtl",
                           "overlays/frame_000000.png", "overlays/frame_000004.png"})
    EXPECT_TRUE(std::filesystem::exists(out / file)) << file;
  std::ifstream in(out / "result.json");
  const auto result = nlohmann::json::parse(in);
  for (const char* key : {"height", "chest", "waist", "hips", "thigh", "upper_arm"})
    EXPECT_GT(result["measurements_cm"][key].get<double>(), 10.0) << key;
  EXPECT_EQ(result["shape"].size(), 20u);
  EXPECT_GT(result["frames_used_for_shape"].get<int>(), 0);
  // The default subject stands wholly in view: nothing to warn about.
  EXPECT_EQ(result["frames_top_cut"].get<int>(), 0);
  EXPECT_EQ(result["warnings"], nlohmann::json::array());
  EXPECT_FALSE(result["frames"][0]["top_cut"].get<bool>());
  EXPECT_GT(result["timings_ms"]["modeling"].get<double>(), 0.0);
  EXPECT_EQ(result["reg"], "l1");
  // The motion of the glb: one keyframe per tracked frame (8), in the BVH too.
  std::ifstream bvh(out / "motion.bvh");
  const std::string text((std::istreambuf_iterator<char>(bvh)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("Frames: 8"), std::string::npos);
  // A second fit replaces the first result in place; a folder that is not a result is kept.
  EXPECT_EQ(RunBodies("fit " + seq + " --out " + out.string() + " --frames 3 --track-only").status,
            0);
  std::filesystem::create_directories(dir / "mine");
  std::ofstream(dir / "mine" / "notes.txt") << "keep";
  const CliRun refused = RunBodies("fit " + seq + " --out " + (dir / "mine").string());
  EXPECT_EQ(refused.status, 2);
  EXPECT_TRUE(std::filesystem::exists(dir / "mine" / "notes.txt"));
}

TEST(BodiesCli, FitRejectsBadInputWithOneLineAndWritesNothing) {
  const auto dir = TempDir("fit_bad");
  const std::string seq = (dir / "seq").string();
  ASSERT_EQ(RunBodies("simulate --out " + seq + " --frames 3 --no-rgb --seed 4").status, 0);
  const auto expect_bad = [&](const std::string& args, const std::string& names,
                              const std::string& out) {
    const CliRun run = RunBodies(args);
    EXPECT_EQ(run.status, 2) << args << "\n" << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << args << "\n" << run.err;
    EXPECT_NE(run.err.find(names), std::string::npos) << args << "\n" << run.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  };
  // Malformed landmarks file.
  const std::string broken = (dir / "broken").string();
  std::filesystem::copy(seq, broken, std::filesystem::copy_options::recursive);
  std::ofstream(dir / "broken" / "landmarks.json") << "{\"format\": \"bodies-landmarks/1\", \"jo";
  expect_bad("fit " + broken + " --out " + (dir / "r1").string(), "landmarks.json",
             (dir / "r1").string());
  // Unwritable output folder (its parent does not exist).
  expect_bad("fit " + seq + " --out /nonexistent/parent/out", "/nonexistent/parent/out",
             "/nonexistent/parent/out");
  // Unknown config key.
  std::ofstream(dir / "config.json") << "{\"weights\": {\"surfce\": 1}}";
  expect_bad("fit " + seq + " --out " + (dir / "r2").string() + " --config " +
                 (dir / "config.json").string(),
             "surfce", (dir / "r2").string());
  // Frames where nobody is in view, and frames without any depth: every frame of the first
  // gets the depth of the third pixel row (no person), of the second all zeros.
  for (const char* kind : {"nobody", "empty"}) {
    const std::string copy = (dir / kind).string();
    std::filesystem::copy(seq, copy, std::filesystem::copy_options::recursive);
    std::filesystem::remove(dir / kind / "landmarks.json");
    for (int f = 0; f < 3; ++f) {
      char name[32];
      std::snprintf(name, sizeof(name), "%06d.png", f);
      const auto path = dir / kind / "depth" / name;
      cv::Mat depth = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(depth.empty());
      if (std::string(kind) == "empty") {
        depth.setTo(0);
      } else {
        for (int y = 0; y < depth.rows; ++y) depth.row(2).copyTo(depth.row(y));
      }
      cv::imwrite(path.string(), depth);
    }
    const std::string out = (dir / (std::string(kind) + "_out")).string();
    expect_bad("fit " + copy + " --out " + out, copy, out);
  }
}

// ---------------------------------------------------------------------------------------------
// bodies train-prior (pose prior from motion capture)

TEST(BodiesCli, TrainPriorUsageAndMissingFolder) {
  const auto dir = TempDir("train_prior_bad");
  const CliRun help = RunBodies("train-prior --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("--bvh"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--stride"), std::string::npos) << help.out;
  const CliRun no_args = RunBodies("train-prior");
  EXPECT_EQ(no_args.status, 2);
  const std::string out = (dir / "prior.json").string();
  const CliRun missing = RunBodies("train-prior --bvh /nonexistent/mocap --out " + out);
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("/nonexistent/mocap"), std::string::npos) << missing.err;
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
  const CliRun stride = RunBodies("train-prior --bvh " + dir.string() + " --stride 0 --out " + out);
  EXPECT_EQ(stride.status, 2) << stride.err;
  EXPECT_NE(stride.err.find("--stride 0"), std::string::npos) << stride.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(BodiesCli, TrainPriorWritesAPriorFromAFewClips) {
  BODIES_REQUIRE_SHARED(cmu, "mocap/cmu");
  const auto dir = TempDir("train_prior");
  // Links, not copies: the clips stay outside data.
  std::filesystem::create_directories(dir / "clips");
  for (const char* name : {"02_03.bvh", "09_01.bvh"})
    std::filesystem::create_symlink(std::filesystem::path(cmu) / name, dir / "clips" / name);
  const std::string out = (dir / "prior.json").string();
  const CliRun run = RunBodies("train-prior --bvh " + (dir / "clips").string() + " --out " + out);
  ASSERT_EQ(run.status, 0) << run.err;
  // (174 - 2) / 4 + 1 + (149 - 2) / 4 + 1 poses.
  EXPECT_NE(run.out.find("trained on 81 poses from 2 clips"), std::string::npos) << run.out;
  std::ifstream in(out);
  const auto prior = nlohmann::json::parse(in);
  EXPECT_EQ(prior["format"], "bodies-pose-prior/1");
  EXPECT_EQ(prior["training_poses"].get<int>(), 81);
  // The file holds a PCA prior: orthonormal modes of the stated dimension, variances positive
  // and decreasing (explained_fraction >= --variance holds by construction; a smaller
  // --variance keeping fewer modes is what can fail).
  const auto& modes = prior["modes"];
  ASSERT_GE(modes.size(), 2u);
  const std::size_t dimension = prior["dimension"].get<std::size_t>();
  for (std::size_t a = 0; a < modes.size(); ++a) {
    ASSERT_EQ(modes[a].size(), dimension);
    for (std::size_t b = a; b < modes.size(); ++b) {
      double dot = 0;
      for (std::size_t k = 0; k < dimension; ++k)
        dot += modes[a][k].get<double>() * modes[b][k].get<double>();
      EXPECT_NEAR(dot, a == b ? 1.0 : 0.0, 1e-9) << a << " " << b;
    }
    EXPECT_GT(prior["variances"][a].get<double>(), 0.0);
  }
  for (std::size_t a = 1; a < modes.size(); ++a)
    EXPECT_LE(prior["variances"][a].get<double>(), prior["variances"][a - 1].get<double>());
  const std::string coarse = (dir / "coarse.json").string();
  ASSERT_EQ(
      RunBodies("train-prior --bvh " + (dir / "clips").string() + " --variance 0.5 --out " + coarse)
          .status,
      0);
  std::ifstream coarse_in(coarse);
  EXPECT_LT(nlohmann::json::parse(coarse_in)["modes"].size(), modes.size());
  EXPECT_FALSE(prior["bone_names"].empty());

  // The fit uses it (recorded in result.json); a missing prior file is bad input.
  const std::string seq = (dir / "seq").string();
  ASSERT_EQ(RunBodies("simulate --out " + seq + " --frames 3 --no-rgb --seed 4").status, 0);
  const auto result = dir / "result";
  const CliRun fit =
      RunBodies("fit " + seq + " --out " + result.string() + " --track-only --prior " + out);
  ASSERT_EQ(fit.status, 0) << fit.err;
  std::ifstream result_in(result / "result.json");
  EXPECT_EQ(nlohmann::json::parse(result_in)["options"]["prior"], out);
  const CliRun missing = RunBodies("fit " + seq + " --out " + (dir / "r2").string() +
                                   " --track-only --prior " + (dir / "none.json").string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("none.json"), std::string::npos) << missing.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "r2"));
}

// ---------------------------------------------------------------------------------------------
// bodies eval (accuracy against ground truth)

TEST(BodiesCli, EvalRejectsUsageErrorsAndMissingFiles) {
  const CliRun none = RunBodies("eval");
  EXPECT_EQ(none.status, 2) << none.err;
  const CliRun odd = RunBodies("eval /a /b /c");
  EXPECT_EQ(odd.status, 2) << odd.err;
  EXPECT_NE(odd.err.find("expected RESULT SEQ pairs, got 3 paths"), std::string::npos) << odd.err;
  EXPECT_EQ(std::count(odd.err.begin(), odd.err.end(), '\n'), 1) << odd.err;
  const CliRun missing = RunBodies("eval /nonexistent/res /nonexistent/seq");
  EXPECT_EQ(missing.status, 2) << missing.err;
  EXPECT_NE(missing.err.find("/nonexistent/res"), std::string::npos) << missing.err;
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
  EXPECT_TRUE(missing.out.empty()) << missing.out;
}

TEST(BodiesCli, EvalReportsJointsOfATrackOnlyFitAndMeasurementsWhenPresent) {
  const auto dir = TempDir("eval");
  const std::string seq = (dir / "seq").string();
  const std::string res = (dir / "res").string();
  ASSERT_EQ(RunBodies("simulate --out " + seq + " --frames 2 --no-rgb --seed 5").status, 0);
  ASSERT_EQ(RunBodies("fit " + seq + " --out " + res + " --track-only").status, 0);

  std::ifstream result_in(dir / "res" / "result.json");
  auto result = nlohmann::json::parse(result_in);
  const CliRun run = RunBodies("eval " + res + " " + seq);
  ASSERT_EQ(run.status, 0) << run.err;
  const auto report = nlohmann::json::parse(run.out);  // stdout holds the JSON only
  EXPECT_EQ(report["format"], "bodies-eval/1");
  ASSERT_EQ(report["sequences"].size(), 1u);
  EXPECT_EQ(report["sequences"][0]["joints_cm"]["samples"].get<int>(), 2 * 15);
  EXPECT_EQ(report["sequences"][0]["joints_cm"]["per_joint_mean"].size(), 15u);
  EXPECT_GT(report["joints_cm"]["mean"].get<double>(), 0.0);
  EXPECT_LT(report["joints_cm"]["mean"].get<double>(), 20.0);
  // A --track-only result measures the fixed shape, here gt's: every measurement exact.
  ASSERT_TRUE(result["measurements_cm"].is_object());
  ASSERT_EQ(report["sequences"][0]["measurements_cm"].size(), 6u);
  for (const auto& [name, m] : report["sequences"][0]["measurements_cm"].items())
    EXPECT_NEAR(m["error"].get<double>(), 0.0, 1e-9) << name;

  // The same result with measurements 0.5 cm above the truth, evaluated twice: two sequences of
  // one subject, an interval of zero width, and no spread.
  std::ifstream gt_in(dir / "seq" / "gt" / "gt.json");
  const auto gt = nlohmann::json::parse(gt_in);
  for (const auto& [name, value] : gt["measurements_cm"].items())
    result["measurements_cm"][name] = value.get<double>() + 0.5;
  const std::string measured = (dir / "measured.json").string();
  std::ofstream(measured) << result.dump();
  const std::string out = (dir / "eval.json").string();
  const CliRun twice = RunBodies("eval " + measured + " " + seq + " " + measured + " " + seq +
                                 " --json-only --out " + out);
  ASSERT_EQ(twice.status, 0) << twice.err;
  EXPECT_TRUE(twice.err.empty()) << twice.err;
  const auto two = nlohmann::json::parse(twice.out);
  EXPECT_EQ(two["sequences_with_measurements"].get<int>(), 2);
  EXPECT_NEAR(two["accuracy_cm"]["chest"]["mean_error"].get<double>(), 0.5, 1e-9);
  EXPECT_EQ(two["accuracy_cm"]["chest"]["verdict"], "pass");
  EXPECT_EQ(two["accuracy_cm"]["upper_arm"]["verdict"], "fail");  // 5 mm, limit 4 mm
  EXPECT_EQ(two["accuracy_cm"]["height"]["verdict"], "no limit");
  ASSERT_EQ(two["repeatability"]["groups"].size(), 1u);
  EXPECT_NEAR(two["repeatability"]["mean_standard_deviation_cm"].get<double>(), 0.0, 1e-12);
  std::ifstream written(out);
  EXPECT_EQ(nlohmann::json::parse(written), two);
}

}  // namespace
