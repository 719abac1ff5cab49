// Bad input to every command, one table: each case prepares its files in a fresh folder, runs
// `bodies` as a user would, and asserts the exit status and the one stderr line that names the
// file; a refused run must have written nothing (the folder's tree is unchanged: no output, no
// staging folder). After the bad-frame rule (io/frame_loss.h) a single unreadable frame is no
// longer fatal: those cases expect exit 0, a warning line naming the file, and the warning in
// result.json; more than 10 % of the frames unreadable is exit 2.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "apps/bodies/cli_test_support.h"

namespace {

namespace fs = std::filesystem;
using bodies::testing::LineCount;
using bodies::testing::ProgramRun;
using bodies::testing::ReadJson;
using bodies::testing::ReadText;
using bodies::testing::RunBodies;
using bodies::testing::TreeOf;
using bodies::testing::UniqueFolder;
using bodies::testing::WriteJson;

constexpr int kFrames = 10;  // so that one bad frame is 10 % (allowed) and two are not

// The simulated sequences the cases copy, made once per test process (each case runs in its
// own process under CTest) and only when a case needs them.
fs::path BaseSequence(bool rgb) {
  static UniqueFolder folder;
  const fs::path seq = folder / (rgb ? "rgb" : "depth");
  if (!fs::exists(seq / "sequence.json")) {
    const ProgramRun run =
        RunBodies("simulate --out " + seq.string() + " --frames " + std::to_string(kFrames) +
                  " --seed 4" + (rgb ? "" : " --no-rgb"));
    EXPECT_EQ(run.status, 0) << run.err;
  }
  return seq;
}

// A track-only fit of the first 3 frames of the base sequence (a valid result for eval and
// measure cases).
fs::path BaseResult() {
  static UniqueFolder folder;
  const fs::path result = folder / "result";
  if (!fs::exists(result / "result.json")) {
    const ProgramRun run = RunBodies("fit " + BaseSequence(false).string() + " --out " +
                                     result.string() + " --track-only --frames 3");
    EXPECT_EQ(run.status, 0) << run.err;
  }
  return result;
}

// dir/seq: a copy of the base sequence.
std::string Sequence(const fs::path& dir, bool rgb = false) {
  fs::copy(BaseSequence(rgb), dir / "seq", fs::copy_options::recursive);
  return (dir / "seq").string();
}

std::string Frame(const fs::path& dir, const char* kind, int index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", index);
  return (dir / "seq" / kind / name).string();
}

void Write(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

// The first half of the file's bytes: a copy cut short.
void Truncate(const fs::path& path) {
  const std::string bytes = ReadText(path);
  Write(path, bytes.substr(0, bytes.size() / 2));
}

void EditJson(const fs::path& path, const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json json = ReadJson(path);
  edit(json);
  WriteJson(path, json);
}

// Every depth frame of dir/seq replaced by `image`.
void ReplaceDepth(const fs::path& dir, const cv::Mat& image) {
  for (int f = 0; f < kFrames; ++f) cv::imwrite(Frame(dir, "depth", f), image);
}

// `fit dir/seq --out dir/out` (track-only: the cases are about reading, not fitting) + extra.
std::string FitArgs(const fs::path& dir, const std::string& extra = "") {
  return "fit " + (dir / "seq").string() + " --out " + (dir / "out").string() + " --track-only" +
         (extra.empty() ? "" : " " + extra);
}

struct BadInputCase {
  std::string name;
  // Prepares the inputs in the case's folder and returns the arguments of `bodies`.
  std::function<std::string(const fs::path& dir)> setup;
  int status;  // the expected exit status
  // Text the stderr line must hold, "{dir}" standing for the case's folder: the file named.
  std::string names;
};

// The case's name in test listings (CTest's names, --gtest_list_tests), not its bytes.
void PrintTo(const BadInputCase& c, std::ostream* out) { *out << c.name; }

std::string Expand(std::string text, const fs::path& dir) {
  const std::string key = "{dir}";
  for (auto at = text.find(key); at != std::string::npos; at = text.find(key))
    text.replace(at, key.size(), dir.string());
  return text;
}

const std::vector<BadInputCase>& Cases() {
  static const std::vector<BadInputCase> cases = {
      // --- fit: the sequence ---
      {"FitTruncatedSequenceJson",
       [](const fs::path& d) {
         Sequence(d);
         Truncate(d / "seq" / "sequence.json");
         return FitArgs(d);
       },
       2, "{dir}/seq/sequence.json: bad JSON"},
      {"FitOneTruncatedDepthPngIsALostFrame",
       [](const fs::path& d) {
         Sequence(d);
         Truncate(Frame(d, "depth", 5));
         return FitArgs(d);
       },
       0, "{dir}/seq/depth/000005.png: truncated PNG"},
      {"FitTwoTruncatedDepthPngsOfTenAreTooMany",
       [](const fs::path& d) {
         Sequence(d);
         Truncate(Frame(d, "depth", 2));
         Truncate(Frame(d, "depth", 6));
         return FitArgs(d);
       },
       2, "{dir}/seq/depth/000002.png: truncated PNG"},
      {"FitOneMissingFrameIsALostFrame",
       [](const fs::path& d) {
         Sequence(d);
         fs::remove(Frame(d, "depth", 7));
         return FitArgs(d);
       },
       0, "{dir}/seq/depth/000007.png: missing or unreadable frame"},
      {"FitMissingFramesOfATruncatedCopy",
       [](const fs::path& d) {
         Sequence(d);
         EditJson(d / "seq" / "sequence.json", [](nlohmann::json& j) { j["frames"] = 20; });
         return FitArgs(d);
       },
       2, "{dir}/seq/depth/000010.png: missing frame: 10 of the 20 frames"},
      {"FitCorruptFirstFrameStartsOnTheSecond",
       [](const fs::path& d) {
         Sequence(d);
         Write(Frame(d, "depth", 0), "not a png");
         return FitArgs(d);
       },
       0, "{dir}/seq/depth/000000.png: not a readable image"},
      {"FitOneFrameOfTheWrongSizeIsALostFrame",
       [](const fs::path& d) {
         Sequence(d);
         cv::imwrite(Frame(d, "depth", 3), cv::Mat(240, 320, CV_16UC1, cv::Scalar(2000)));
         return FitArgs(d);
       },
       0, "{dir}/seq/depth/000003.png: frame is 320x240, sequence.json says 640x480"},
      {"FitWrongFrameSizeInSequenceJson",
       [](const fs::path& d) {
         Sequence(d);
         EditJson(d / "seq" / "sequence.json", [](nlohmann::json& j) {
           j["width"] = 320;
           j["height"] = 240;
           j["intrinsics"]["cx"] = 159.5;
           j["intrinsics"]["cy"] = 119.5;
         });
         return FitArgs(d);
       },
       2, "{dir}/seq/depth/000000.png: frame is 640x480, sequence.json says 320x240"},
      {"FitEightBitRgbImageAsDepth",
       [](const fs::path& d) {
         Sequence(d);
         ReplaceDepth(d, cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 120, 200)));
         return FitArgs(d);
       },
       2, "{dir}/seq/depth/000000.png: depth must be a 16-bit single-channel PNG (got 8-bit, 3"},
      {"FitOneTruncatedRgbPngGivesTheTextureNothing",
       [](const fs::path& d) {
         Sequence(d, /*rgb=*/true);
         Truncate(Frame(d, "rgb", 5));  // texture_stride 5: frames 0 and 5
         return FitArgs(d);
       },
       0, "{dir}/seq/rgb/000005.png: truncated PNG"},
      {"FitNegativeIntrinsics",
       [](const fs::path& d) {
         Sequence(d);
         EditJson(d / "seq" / "sequence.json",
                  [](nlohmann::json& j) { j["intrinsics"]["fx"] = -570.3; });
         return FitArgs(d);
       },
       2, "{dir}/seq/sequence.json"},
      {"FitZeroFrames",
       [](const fs::path& d) {
         Sequence(d);
         EditJson(d / "seq" / "sequence.json", [](nlohmann::json& j) { j["frames"] = 0; });
         return FitArgs(d);
       },
       2, "{dir}/seq/sequence.json: \"frames\" must be positive"},
      {"FitEmptyDepthEverywhere",
       [](const fs::path& d) {
         Sequence(d);
         fs::remove(d / "seq" / "landmarks.json");
         EditJson(d / "seq" / "sequence.json", [](nlohmann::json& j) { j["landmarks"] = nullptr; });
         ReplaceDepth(d, cv::Mat(480, 640, CV_16UC1, cv::Scalar(0)));
         return FitArgs(d);
       },
       2, "{dir}/seq: the fit failed"},
      {"FitDepthOf65535Everywhere",
       [](const fs::path& d) {
         Sequence(d);
         fs::remove(d / "seq" / "landmarks.json");
         EditJson(d / "seq" / "sequence.json", [](nlohmann::json& j) { j["landmarks"] = nullptr; });
         ReplaceDepth(d, cv::Mat(480, 640, CV_16UC1, cv::Scalar(65535)));
         return FitArgs(d);
       },
       2, "{dir}/seq: the fit failed"},
      {"FitMissingSequence", [](const fs::path& d) { return FitArgs(d); }, 2,
       "{dir}/seq/sequence.json: missing"},
      // --- fit: landmarks ---
      {"FitStringInOneLandmarksEntryTracksThatFrameWithout",
       [](const fs::path& d) {
         Sequence(d);
         EditJson(d / "seq" / "landmarks.json",
                  [](nlohmann::json& j) { j["frames"][3]["positions"][0][1] = "x"; });
         return FitArgs(d);
       },
       0, "{dir}/seq/landmarks.json: frames[3].positions[0]: expected a number"},
      {"FitStringsInEveryLandmarksEntry",
       [](const fs::path& d) {
         Sequence(d);
         EditJson(d / "seq" / "landmarks.json", [](nlohmann::json& j) {
           for (auto& frame : j["frames"]) frame["positions"][0][1] = "x";
         });
         return FitArgs(d);
       },
       2, "{dir}/seq/landmarks.json: frames[0].positions[0]: expected a number"},
      {"FitTruncatedLandmarksJson",
       [](const fs::path& d) {
         Sequence(d);
         Truncate(d / "seq" / "landmarks.json");
         return FitArgs(d);
       },
       2, "{dir}/seq/landmarks.json: bad JSON"},
      // --- fit: the output, the model, the options ---
      {"FitOutputParentMissing",
       [](const fs::path& d) {
         Sequence(d);
         return "fit " + (d / "seq").string() + " --out " + (d / "no" / "out").string();
       },
       2, "{dir}/no/out: parent folder does not exist"},
      {"FitOutputIsAFile",
       [](const fs::path& d) {
         Sequence(d);
         Write(d / "out", "a file");
         return FitArgs(d);
       },
       2, "{dir}/out: exists and is not a folder"},
      {"FitOutputFolderIsNotAResult",
       [](const fs::path& d) {
         Sequence(d);
         fs::create_directories(d / "out");
         Write(d / "out" / "notes.txt", "mine");
         return FitArgs(d);
       },
       2, "{dir}/out: exists and is not a previous output (no result.json)"},
      {"FitBadModelFolder",
       [](const fs::path& d) {
         Sequence(d);
         fs::create_directories(d / "mh");
         return FitArgs(d, "--model makehuman:" + (d / "mh").string());
       },
       2, "{dir}/mh"},
      {"FitUnknownConfigKey",
       [](const fs::path& d) {
         Sequence(d);
         Write(d / "config.json", R"({"weights": {"surfce": 1}})");
         return FitArgs(d, "--config " + (d / "config.json").string());
       },
       2, "surfce"},
      {"FitBadConfigValue",
       [](const fs::path& d) {
         Sequence(d);
         Write(d / "config.json", R"({"weights": {"surface": "heavy"}})");
         return FitArgs(d, "--config " + (d / "config.json").string());
       },
       2, "{dir}/config.json"},
      {"FitTruncatedConfig",
       [](const fs::path& d) {
         Sequence(d);
         Write(d / "config.json", R"({"weights": {"surf)");
         return FitArgs(d, "--config " + (d / "config.json").string());
       },
       2, "{dir}/config.json: bad JSON"},
      {"FitMissingPrior",
       [](const fs::path& d) {
         Sequence(d);
         return FitArgs(d, "--prior " + (d / "prior.json").string());
       },
       2, "{dir}/prior.json"},
      {"FitGarbageShapeFromResult",
       [](const fs::path& d) {
         Sequence(d);
         Write(d / "old.json", "[1, 2");
         return FitArgs(d, "--shape-from " + (d / "old.json").string());
       },
       2, "{dir}/old.json: bad JSON"},
      {"FitUnknownRegularisation",
       [](const fs::path& d) {
         Sequence(d);
         return FitArgs(d, "--reg l3");
       },
       2, "--reg l3: expected 'l1' or 'l2'"},
      {"FitNegativeFrameCount",
       [](const fs::path& d) {
         Sequence(d);
         return FitArgs(d, "--frames -1");
       },
       2, "--frames: must be >= 0"},
      // --- simulate ---
      {"SimulateGarbageBvh",
       [](const fs::path& d) {
         Write(d / "garbage.bvh", "HIERARCHY\nROOT Hips\n{ OFFSET x y\n");
         return "simulate --out " + (d / "out").string() +
                " --frames 2 --motion bvh:" + (d / "garbage.bvh").string();
       },
       2, "{dir}/garbage.bvh"},
      {"SimulateZeroFrames",
       [](const fs::path& d) { return "simulate --out " + (d / "out").string() + " --frames 0"; },
       2, "frames"},
      {"SimulateUnknownNoise",
       [](const fs::path& d) {
         return "simulate --out " + (d / "out").string() + " --noise bogus";
       },
       2, "--noise bogus: expected 'kinect1' or 'none'"},
      {"SimulateIntoAFolderThatIsNotASequence",
       [](const fs::path& d) {
         fs::create_directories(d / "out");
         Write(d / "out" / "notes.txt", "mine");
         return "simulate --out " + (d / "out").string() + " --frames 2";
       },
       2, "{dir}/out: exists and is not a previous output (no sequence.json)"},
      {"SimulateBadModelFolder",
       [](const fs::path& d) {
         fs::create_directories(d / "mh");
         return "simulate --out " + (d / "out").string() +
                " --frames 2 --model makehuman:" + (d / "mh").string();
       },
       2, "{dir}/mh"},
      // --- train-prior ---
      {"TrainPriorGarbageBvh",
       [](const fs::path& d) {
         fs::create_directories(d / "clips");
         Write(d / "clips" / "garbage.bvh", "HIERARCHY\nROOT Hips\n{ OFFSET x y\n");
         return "train-prior --bvh " + (d / "clips").string() + " --out " +
                (d / "prior.json").string();
       },
       2, "{dir}/clips/garbage.bvh"},
      {"TrainPriorMissingFolder",
       [](const fs::path& d) {
         return "train-prior --bvh " + (d / "clips").string() + " --out " +
                (d / "prior.json").string();
       },
       2, "{dir}/clips"},
      // --- eval ---
      {"EvalMissingResult",
       [](const fs::path& d) {
         return "eval " + (d / "result").string() + " " + BaseSequence(false).string();
       },
       2, "{dir}/result"},
      {"EvalTruncatedResultJson",
       [](const fs::path& d) {
         fs::copy(BaseResult(), d / "result", fs::copy_options::recursive);
         Truncate(d / "result" / "result.json");
         return "eval " + (d / "result").string() + " " + BaseSequence(false).string();
       },
       2, "{dir}/result/result.json: bad JSON"},
      {"EvalSequenceWithoutGroundTruth",
       [](const fs::path& d) {
         Sequence(d);
         fs::remove_all(d / "seq" / "gt");
         return "eval " + BaseResult().string() + " " + (d / "seq").string();
       },
       2, "{dir}/seq/gt/gt.json"},
      {"EvalUnwritableReport",
       [](const fs::path& d) {
         return "eval " + BaseResult().string() + " " + BaseSequence(false).string() +
                " --json-only --out " + (d / "no" / "eval.json").string();
       },
       2, "{dir}/no/eval.json"},
      // --- measure ---
      {"MeasureMissingResult",
       [](const fs::path& d) { return "measure " + (d / "result").string(); }, 2, "{dir}/result"},
      {"MeasureTruncatedResultJson",
       [](const fs::path& d) {
         fs::copy(BaseResult(), d / "result", fs::copy_options::recursive);
         Truncate(d / "result" / "result.json");
         return "measure " + (d / "result").string();
       },
       2, "{dir}/result/result.json: bad JSON"},
      {"MeasureUnknownBlendshape",
       [](const fs::path&) { return std::string("measure --model default --shape no-such=1"); }, 2,
       "no-such"},
      // --- model ---
      {"ModelInfoUnknownModel",
       [](const fs::path&) { return std::string("model info --model nonsense"); }, 2, "nonsense"},
      {"ModelExportUnknownFormat",
       [](const fs::path& d) { return "model export --out " + (d / "a.xyz").string(); }, 2,
       "{dir}/a.xyz: unknown output format"},
      {"ModelExportTruncatedPose",
       [](const fs::path& d) {
         Write(d / "pose.json", "[0, 1,");
         return "model export --pose " + (d / "pose.json").string() + " --out " +
                (d / "a.obj").string();
       },
       2, "{dir}/pose.json: bad JSON"},
      // --- import ---
      {"ImportMissingSource",
       [](const fs::path& d) {
         return "import png " + (d / "frames").string() + " --out " + (d / "out").string();
       },
       2, "{dir}/frames"},
      {"ImportGarbagePcd",
       [](const fs::path& d) {
         Write(d / "a.pcd", "# .PCD v0.7\nFIELDS x y\nnonsense\n");
         return "import pcd " + (d / "a.pcd").string() + " --out " + (d / "out").string();
       },
       2, "{dir}/a.pcd"},
      // --- demo ---
      {"DemoOutputIsAFile",
       [](const fs::path& d) {
         Write(d / "out", "a file");
         return "demo --frames 2 --out " + (d / "out").string();
       },
       2, "{dir}/out: exists and is not a folder"},
  };
  return cases;
}

class BadInput : public ::testing::TestWithParam<BadInputCase> {};

TEST_P(BadInput, ExitStatusOneLineNamingTheFileAndNothingWritten) {
  const BadInputCase& c = GetParam();
  UniqueFolder dir;
  const std::string args = c.setup(dir.path());
  const auto before = TreeOf(dir.path());
  const ProgramRun run = RunBodies(args);
  const std::string names = Expand(c.names, dir.path());
  EXPECT_EQ(run.status, c.status) << args << "\n" << run.err;
  if (c.status != 0) {
    EXPECT_EQ(LineCount(run.err), 1) << args << "\n" << run.err;
    EXPECT_EQ(run.err.rfind("bodies: ", 0), 0u) << run.err;
    EXPECT_NE(run.err.find(names), std::string::npos) << args << "\n" << run.err;
    EXPECT_EQ(TreeOf(dir.path()), before) << args << ": a refused run wrote something";
    return;
  }
  // A lost frame (or a frame without landmarks): one warning line names the file, result.json
  // holds the warning.
  const std::string warning_line = "bodies: warning: " + (dir / "seq").string() + ": ";
  EXPECT_NE(run.err.find(warning_line), std::string::npos) << run.err;
  int naming = 0;
  for (std::size_t at = run.err.find(names); at != std::string::npos;
       at = run.err.find(names, at + 1))
    ++naming;
  EXPECT_EQ(naming, 1) << run.err;
  const nlohmann::json result = ReadJson(dir / "out" / "result.json");
  bool warned = false;
  for (const auto& warning : result["warnings"])
    warned |= warning.get<std::string>().find(names) != std::string::npos;
  EXPECT_TRUE(warned) << result["warnings"];
  EXPECT_FALSE(result["interrupted"].get<bool>());
  EXPECT_EQ(result["frames"].size(), static_cast<std::size_t>(kFrames));
}

INSTANTIATE_TEST_SUITE_P(EveryCommand, BadInput, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<BadInputCase>& param) {
                           return param.param.name;
                         });

// The table covers every command and has the 30 cases the issue asks for at least.
TEST(BadInputTable, CoversEveryCommand) {
  EXPECT_GE(Cases().size(), 30u);
  for (const char* command :
       {"Fit", "Simulate", "TrainPrior", "Eval", "Measure", "Model", "Import", "Demo"}) {
    int cases = 0;
    for (const BadInputCase& c : Cases()) cases += c.name.rfind(command, 0) == 0;
    EXPECT_GT(cases, 0) << command;
  }
}

}  // namespace
