// `bodies fit`'s quality verdict (result.json "quality", exit 2 and nothing written when failed)
// and `--shape-from`: a previous result, or the default without gt, end to end.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <utility>
#include <vector>

#include "testing/run_program.h"

namespace {

namespace fs = std::filesystem;
using bodies::testing::ProgramRun;

ProgramRun RunBodies(const std::string& args) {
  return bodies::testing::RunProgram(std::string(BODIES_EXE " ") + args);
}

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

void WriteJson(const fs::path& path, const nlohmann::json& json) {
  std::ofstream(path) << json.dump(1);
}

// Every pixel within this distance of a bone of the true skeleton is the person's: the body's
// half-width about its bones is under 0.2 m (the chest), and the hands and feet reach some
// 0.2 m past the wrist and ankle joints.
constexpr double kBodyRadiusM = 0.3;

double DistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

// Zeroes the depth of the person in frame `index` of the simulated sequence `seq` (within
// kBodyRadiusM of the bones of gt.json's joints): what is left is the floor and the wall.
void RemovePerson(const fs::path& seq, int index) {
  const nlohmann::json info = ReadJson(seq / "sequence.json");
  const nlohmann::json gt = ReadJson(seq / "gt" / "gt.json");
  const double fx = info["intrinsics"]["fx"], fy = info["intrinsics"]["fy"];
  const double cx = info["intrinsics"]["cx"], cy = info["intrinsics"]["cy"];
  const double depth_scale = info["depth_scale"];
  const nlohmann::json& joints = gt["frames"][static_cast<std::size_t>(index)]["joints_camera"];
  const auto joint = [&](const char* name) {
    const auto& j = joints[name];
    return Eigen::Vector3d(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
  };
  static const std::pair<const char*, const char*> kBones[] = {{"head", "neck"},
                                                               {"neck", "torso"},
                                                               {"neck", "left_shoulder"},
                                                               {"left_shoulder", "left_elbow"},
                                                               {"left_elbow", "left_hand"},
                                                               {"neck", "right_shoulder"},
                                                               {"right_shoulder", "right_elbow"},
                                                               {"right_elbow", "right_hand"},
                                                               {"torso", "left_hip"},
                                                               {"left_hip", "left_knee"},
                                                               {"left_knee", "left_foot"},
                                                               {"torso", "right_hip"},
                                                               {"right_hip", "right_knee"},
                                                               {"right_knee", "right_foot"},
                                                               {"left_hip", "right_hip"}};
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", index);
  const std::string file = (seq / "depth" / name).string();
  cv::Mat depth = cv::imread(file, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1) << file;
  int removed = 0;
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      std::uint16_t& value = depth.at<std::uint16_t>(y, x);
      if (value == 0) continue;
      const double z = value * depth_scale;
      const Eigen::Vector3d p((x - cx) / fx * z, (y - cy) / fy * z, z);
      for (const auto& [a, b] : kBones) {
        if (DistanceToSegment(p, joint(a), joint(b)) < kBodyRadiusM) {
          value = 0;
          ++removed;
          break;
        }
      }
    }
  }
  ASSERT_GT(removed, 5000) << file;  // the person covers some 20000 pixels at 2.5 m
  ASSERT_TRUE(cv::imwrite(file, depth)) << file;
}

// One small simulated sequence of the default model for the whole suite (5 frames of a random
// subject turning; tracking takes 0.2-0.5 s a frame).
class FitQualityCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new fs::path(fs::temp_directory_path() /
                           ("bodies_fit_quality_cli_" + std::to_string(::getpid())));
    fs::remove_all(*folder_);
    fs::create_directories(*folder_);
    const ProgramRun run =
        RunBodies("simulate --out " + Seq().string() + " --frames 5 --no-rgb --seed 4");
    ASSERT_EQ(run.status, 0) << run.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*folder_);
    delete folder_;
    folder_ = nullptr;
  }
  static fs::path Seq() { return *folder_ / "seq"; }
  // A track-only result of the sequence's first frame, with the true shape (--shape-from gt,
  // the default there); fitted once for the suite, never modified.
  static fs::path KnownResult() {
    const fs::path result = *folder_ / "known";
    if (!fs::exists(result / "result.json")) {
      const ProgramRun run = RunBodies("fit " + Seq().string() + " --out " + result.string() +
                                       " --track-only --frames 1");
      EXPECT_EQ(run.status, 0) << run.err;
    }
    return result;
  }
  // A fresh folder of this test's own.
  static fs::path Dir(const std::string& name) {
    const fs::path dir = *folder_ / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
  }
  // A copy of the sequence without its ground truth (as a real recording comes).
  static fs::path CopyWithoutGroundTruth(const fs::path& dir) {
    const fs::path copy = dir / "seq";
    fs::copy(Seq(), copy, fs::copy_options::recursive);
    fs::remove_all(copy / "gt");
    return copy;
  }

 private:
  static fs::path* folder_;
};
fs::path* FitQualityCli::folder_ = nullptr;

TEST_F(FitQualityCli, ASimulatedDefaultModelSequenceIsGood) {
  const fs::path dir = Dir("good");
  const ProgramRun run =
      RunBodies("fit " + Seq().string() + " --out " + (dir / "r").string() + " --track-only");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("quality good: 5 of 5 frames tracked"), std::string::npos) << run.out;
  EXPECT_EQ(run.err.find("warning"), std::string::npos) << run.err;
  const nlohmann::json result = ReadJson(dir / "r" / "result.json");
  const nlohmann::json& quality = result["quality"];
  EXPECT_EQ(quality["verdict"], "good");
  EXPECT_EQ(quality["reasons"], nlohmann::json::array());
  EXPECT_EQ(quality["frames"], 5);
  EXPECT_EQ(quality["frames_tracked"], 5);
  EXPECT_EQ(quality["frames_lost"], 0);
  EXPECT_EQ(quality["frames_rejected"], 0);  // --track-only: no frame is for the shape
  EXPECT_EQ(quality["frames_border_cut"], 0);
  // A well tracked simulated frame (docs/2026-12-19-fit-quality.md): 0.9 and more.
  EXPECT_GT(quality["explained_median"].get<double>(), 0.85);
  EXPECT_GT(quality["overlap_median"].get<double>(), 0.9);
  EXPECT_FALSE(result["frames"][0]["border_cut"].get<bool>());
}

// The person walks out after the first frame: what is left to track is the floor and the wall.
TEST_F(FitQualityCli, ASequenceWithoutThePersonFailsAndWritesNothing) {
  const fs::path dir = Dir("empty");
  const fs::path seq = dir / "seq";
  fs::copy(Seq(), seq, fs::copy_options::recursive);
  for (int f = 1; f < 5; ++f) RemovePerson(seq, f);
  for (const std::string mode : {"track-only", "full"}) {
    const fs::path out = dir / mode;
    const ProgramRun run = RunBodies("fit " + seq.string() + " --out " + out.string() +
                                     (mode == "full" ? "" : " --track-only"));
    EXPECT_EQ(run.status, 2) << mode << "\n" << run.out << run.err;
    EXPECT_NE(run.err.find(seq.string()), std::string::npos) << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_EQ(run.out.find("wrote"), std::string::npos) << run.out;
    EXPECT_FALSE(fs::exists(out)) << mode;
    // The track's verdict says why (the full fit may already have no frame for the shape).
    if (mode == "track-only") {
      EXPECT_NE(run.err.find("the fit failed: "), std::string::npos) << run.err;
    }
  }
  for (const fs::directory_entry& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename(), "seq") << "left behind: " << entry.path();
}

TEST_F(FitQualityCli, ShapeFromAResultTracksWithItsShape) {
  const fs::path dir = Dir("shape_from");
  // The subject's true shape, through a track-only result.
  const fs::path first = KnownResult();
  const nlohmann::json known = ReadJson(first / "result.json");
  ASSERT_EQ(known["options"]["shape_from"], "gt");
  const nlohmann::json truth = ReadJson(Seq() / "gt" / "gt.json")["shape"];
  for (const auto& [name, weight] : truth.items())
    EXPECT_DOUBLE_EQ(known["shape"][name].get<double>(), weight.get<double>()) << name;

  // The same person in a recording without gt: the folder, or its result.json.
  const fs::path seq = CopyWithoutGroundTruth(dir);
  for (const fs::path& from : {first, first / "result.json"}) {
    const fs::path out = dir / ("again_" + from.filename().string());
    const ProgramRun run = RunBodies("fit " + seq.string() + " --out " + out.string() +
                                     " --track-only --frames 1 --shape-from " + from.string());
    ASSERT_EQ(run.status, 0) << run.err;
    const nlohmann::json again = ReadJson(out / "result.json");
    EXPECT_EQ(again["shape"], known["shape"]);
    EXPECT_EQ(again["measurements_cm"], known["measurements_cm"]);
    EXPECT_EQ(again["options"]["shape_from"], from.string());
  }
}

TEST_F(FitQualityCli, ShapeFromAResultOfAnotherBasisOrBadFileFailsNamingTheFile) {
  const fs::path dir = Dir("shape_from_bad");
  const nlohmann::json result = ReadJson(KnownResult() / "result.json");
  struct Case {
    std::string name;
    nlohmann::json json;  // null: not JSON at all
    std::string mentions;
  };
  std::vector<Case> cases;
  cases.push_back({"basis", result, "basis 'macro'"});
  cases.back().json["basis"] = "macro";
  cases.push_back({"model", result, "model 'makehuman:/elsewhere'"});
  cases.back().json["model"] = "makehuman:/elsewhere";
  cases.push_back({"unknown", result, "unknown blendshape 'no-such-shape'"});
  cases.back().json["shape"]["no-such-shape"] = 0.5;
  cases.push_back({"lacks", result, "lacks blendshape"});
  cases.back().json["shape"].erase(cases.back().json["shape"].begin());
  cases.push_back({"notjson", nullptr, "bad JSON"});
  for (const Case& c : cases) {
    const fs::path file = dir / (c.name + ".json");
    if (c.json.is_null())
      std::ofstream(file) << "{\"format\": ";
    else
      WriteJson(file, c.json);
    const fs::path out = dir / ("r_" + c.name);
    const ProgramRun run = RunBodies("fit " + Seq().string() + " --out " + out.string() +
                                     " --track-only --frames 1 --shape-from " + file.string());
    EXPECT_EQ(run.status, 2) << c.name << "\n" << run.err;
    EXPECT_NE(run.err.find(file.string()), std::string::npos) << c.name << "\n" << run.err;
    EXPECT_NE(run.err.find(c.mentions), std::string::npos) << c.name << "\n" << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << c.name << "\n" << run.err;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
}

// A real recording has no gt/gt.json: --track-only tracks with the mean shape unless told.
TEST_F(FitQualityCli, WithoutGroundTruthTheMeanShapeIsTheDefault) {
  const fs::path dir = Dir("no_gt");
  const fs::path seq = CopyWithoutGroundTruth(dir);
  const ProgramRun run = RunBodies("fit " + seq.string() + " --out " + (dir / "r").string() +
                                   " --track-only --frames 1");
  ASSERT_EQ(run.status, 0) << run.err;
  const nlohmann::json result = ReadJson(dir / "r" / "result.json");
  EXPECT_EQ(result["options"]["shape_from"], "mean");
  EXPECT_EQ(result["model"], "default");
  for (const auto& [name, weight] : result["shape"].items())
    EXPECT_EQ(weight.get<double>(), 0.0) << name;
  // Asking for gt there names the missing file.
  const ProgramRun gt = RunBodies("fit " + seq.string() + " --out " + (dir / "g").string() +
                                  " --track-only --frames 1 --shape-from gt");
  EXPECT_EQ(gt.status, 2);
  EXPECT_NE(gt.err.find((seq / "gt" / "gt.json").string()), std::string::npos) << gt.err;
}

}  // namespace
