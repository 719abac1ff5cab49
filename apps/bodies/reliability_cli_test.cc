// A long recording survives a bad frame, an interrupted run keeps what it did, and a write that
// fails (disk full) leaves nothing: `bodies fit` and `bodies simulate` end to end.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "apps/bodies/cli_test_support.h"
#include "pipeline/evaluation.h"

namespace {

namespace fs = std::filesystem;
using bodies::testing::LineCount;
using bodies::testing::ProgramRun;
using bodies::testing::ReadJson;
using bodies::testing::ReadText;
using bodies::testing::RunBodies;
using bodies::testing::TreeOf;
using bodies::testing::UniqueFolder;

std::string DepthFrame(const fs::path& seq, int index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", index);
  return (seq / "depth" / name).string();
}

// The first half of the PNG's bytes: a download cut short.
void Truncate(const std::string& path) {
  const std::string bytes = ReadText(path);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
}

// The count of stderr lines that contain `text`.
int LinesWith(const std::string& err, const std::string& text) {
  int lines = 0;
  std::size_t start = 0;
  while (start < err.size()) {
    std::size_t end = err.find('\n', start);
    if (end == std::string::npos) end = err.size();
    lines += err.substr(start, end - start).find(text) != std::string::npos;
    start = end + 1;
  }
  return lines;
}

// Per frame, the mean distance (cm) of result.json's joints from gt.json's.
std::vector<double> JointErrorsCm(const fs::path& result, const fs::path& seq) {
  const nlohmann::json fitted = ReadJson(result / "result.json")["frames"];
  const nlohmann::json truth = ReadJson(seq / "gt" / "gt.json")["frames"];
  std::vector<double> errors;
  for (std::size_t f = 0; f < fitted.size(); ++f) {
    double sum = 0;
    int joints = 0;
    for (const auto& [name, p] : fitted[f]["joints_camera"].items()) {
      const nlohmann::json& t = truth[f]["joints_camera"][name];
      sum += std::hypot(p[0].get<double>() - t[0].get<double>(),
                        p[1].get<double>() - t[1].get<double>(),
                        p[2].get<double>() - t[2].get<double>());
      ++joints;
    }
    errors.push_back(100 * sum / std::max(joints, 1));
  }
  return errors;
}

// One corrupt depth frame of ten in the middle, and a corrupt first frame: each is a lost frame
// (marked in result.json with the reason, one warning line on stderr, its pose interpolated), the
// frames around it are tracked as well as without it, and the fit exits 0.
TEST(Reliability, FitSurvivesACorruptFrameInTheMiddleAndAtTheStart) {
  UniqueFolder dir;
  const fs::path seq = dir / "seq";
  ASSERT_EQ(RunBodies("simulate --out " + seq.string() + " --frames 10 --no-rgb --seed 4").status,
            0);
  const ProgramRun clean =
      RunBodies("fit " + seq.string() + " --out " + (dir / "clean").string() + " --track-only");
  ASSERT_EQ(clean.status, 0) << clean.err;
  const std::vector<double> clean_cm = JointErrorsCm(dir / "clean", seq);
  ASSERT_EQ(clean_cm.size(), 10u);

  for (const int bad : {4, 0}) {
    const fs::path copy = dir / ("bad" + std::to_string(bad));
    fs::copy(seq, copy, fs::copy_options::recursive);
    Truncate(DepthFrame(copy, bad));
    const fs::path out = dir / ("out" + std::to_string(bad));
    const ProgramRun run =
        RunBodies("fit " + copy.string() + " --out " + out.string() + " --track-only");
    ASSERT_EQ(run.status, 0) << run.err;
    // One line names the frame, in a warning.
    EXPECT_EQ(LinesWith(run.err, DepthFrame(copy, bad)), 1) << run.err;
    EXPECT_EQ(LinesWith(run.err, "bodies: warning: "), LineCount(run.err)) << run.err;
    const nlohmann::json result = ReadJson(out / "result.json");
    EXPECT_FALSE(result["interrupted"].get<bool>());
    EXPECT_EQ(result["frames_unreadable"].get<int>(), 1);
    ASSERT_EQ(result["frames"].size(), 10u);
    const nlohmann::json& lost = result["frames"][static_cast<std::size_t>(bad)];
    EXPECT_EQ(lost["reason"], "unreadable frame");
    EXPECT_NE(lost["read_error"].get<std::string>().find(DepthFrame(copy, bad)), std::string::npos);
    EXPECT_NE(lost["read_error"].get<std::string>().find("truncated PNG"), std::string::npos)
        << lost["read_error"];
    // Its pose is interpolated between the frames around it (the next one's for the first).
    const nlohmann::json& frames = result["frames"];
    for (std::size_t k = 0; k < lost["pose"].size(); ++k) {
      const double expected =
          bad == 0
              ? frames[1]["pose"][k].get<double>()
              : 0.5 * (frames[3]["pose"][k].get<double>() + frames[5]["pose"][k].get<double>());
      EXPECT_NEAR(lost["pose"][k].get<double>(), expected, 1e-12) << k;
    }
    ASSERT_EQ(result["warnings"].size(), 1u) << result["warnings"];
    EXPECT_NE(result["warnings"][0].get<std::string>().find("1 of 10 frames could not be read"),
              std::string::npos)
        << result["warnings"][0];
    // Every other frame is tracked, as well as without the lost one: the median joint error
    // over them within 0.3 cm of the clean fit's. The median, because this turn has an odd
    // frame of 3-6 cm with or without a lost frame (seeds 2, 4, 5), and which frame it is moves
    // with the last bits of libm's results on another CPU (CI); the mean followed it.
    const std::vector<double> bad_cm = JointErrorsCm(out, copy);
    ASSERT_EQ(bad_cm.size(), 10u);
    std::vector<double> clean_tracked, bad_tracked;
    for (std::size_t f = 0; f < 10; ++f) {
      if (f == static_cast<std::size_t>(bad)) continue;
      EXPECT_TRUE(result["frames"][f]["read_error"].is_null()) << f;
      EXPECT_GT(result["frames"][f]["explained"].get<double>(), 0.5) << f;
      clean_tracked.push_back(clean_cm[f]);
      bad_tracked.push_back(bad_cm[f]);
    }
    const double clean_median = bodies::Percentile(clean_tracked, 50);
    const double bad_median = bodies::Percentile(bad_tracked, 50);
    EXPECT_LT(bad_median, clean_median + 0.3) << "frame " << bad << " lost";
    std::printf(
        "[ numbers  ] frame %d corrupt: the 9 tracked frames' median joint error %.2f cm (clean "
        "fit %.2f cm); the lost frame's interpolated pose %.2f cm (tracked %.2f cm)\n",
        bad, bad_median, clean_median, bad_cm[static_cast<std::size_t>(bad)],
        clean_cm[static_cast<std::size_t>(bad)]);
  }
}

// SIGTERM after the 4th frame of 12 (BODIES_TEST_SIGTERM_AFTER_FRAMES raises it in the child,
// through its handler, as `kill` would): the fit stops there and writes a complete result of the
// 4 frames done, "interrupted": true, exit 128 + 15; eval reads it.
TEST(Reliability, FitInterruptedBySigtermWritesTheFramesDone) {
  UniqueFolder dir;
  const fs::path seq = dir / "seq";
  ASSERT_EQ(RunBodies("simulate --out " + seq.string() + " --frames 12 --no-rgb --seed 4").status,
            0);
  const fs::path out = dir / "result";
  const ProgramRun run = RunBodies("fit " + seq.string() + " --out " + out.string(),
                                   "BODIES_TEST_SIGTERM_AFTER_FRAMES=4");
  EXPECT_EQ(run.status, 128 + 15) << run.err;
  EXPECT_NE(run.err.find("interrupted by SIGTERM after 4 of 12 frames"), std::string::npos)
      << run.err;
  const nlohmann::json result = ReadJson(out / "result.json");
  EXPECT_TRUE(result["interrupted"].get<bool>());
  ASSERT_EQ(result["frames"].size(), 4u);
  EXPECT_EQ(result["frames"][3]["index"], 3);
  EXPECT_GT(result["frames_used_for_shape"].get<int>(), 0);
  for (const char* file : {"result.json", "body_rest.obj", "body.glb", "motion.bvh", "tags.svg"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  EXPECT_NE(ReadText(out / "motion.bvh").find("Frames: 4"), std::string::npos);
  // Nothing else beside the result: no staging folder left.
  for (const std::string& path : TreeOf(dir.path()))
    EXPECT_NE(path.rfind('.', 0), 0u) << "left behind: " << path;
  const ProgramRun eval = RunBodies("eval " + out.string() + " " + seq.string() + " --json-only");
  ASSERT_EQ(eval.status, 0) << eval.err;
  EXPECT_EQ(nlohmann::json::parse(eval.out)["sequences"][0]["frames"].get<int>(), 4);
}

// Offline, an interrupt in the second pass keeps the first pass whole (tracked with the shape
// before its solve, as a finished fit's last pass).
TEST(Reliability, OfflineFitInterruptedInItsSecondPassKeepsTheFirst) {
  UniqueFolder dir;
  const fs::path seq = dir / "seq";
  ASSERT_EQ(RunBodies("simulate --out " + seq.string() + " --frames 6 --no-rgb --seed 4").status,
            0);
  const fs::path out = dir / "result";
  const ProgramRun run =
      RunBodies("fit " + seq.string() + " --out " + out.string() + " --mode offline",
                "BODIES_TEST_SIGTERM_AFTER_FRAMES=8");
  EXPECT_EQ(run.status, 128 + 15) << run.err;
  const nlohmann::json result = ReadJson(out / "result.json");
  EXPECT_TRUE(result["interrupted"].get<bool>());
  EXPECT_EQ(result["passes"].get<int>(), 1);
  EXPECT_EQ(result["frames"].size(), 6u);
}

// SIGTERM after 3 of 10 simulated frames: a valid bodies-seq/1 of 3 frames (sequence.json,
// depth, landmarks and gt agree), gt.json "interrupted": true, and `fit` reads it.
TEST(Reliability, SimulateInterruptedBySigtermWritesAValidShorterSequence) {
  UniqueFolder dir;
  const fs::path seq = dir / "seq";
  const ProgramRun run = RunBodies("simulate --out " + seq.string() + " --frames 10 --seed 4",
                                   "BODIES_TEST_SIGTERM_AFTER_FRAMES=3");
  EXPECT_EQ(run.status, 128 + 15) << run.err;
  EXPECT_NE(run.err.find("interrupted by SIGTERM after 3 of 10 frames"), std::string::npos)
      << run.err;
  EXPECT_EQ(ReadJson(seq / "sequence.json")["frames"].get<int>(), 3);
  EXPECT_TRUE(fs::exists(DepthFrame(seq, 2)));
  EXPECT_FALSE(fs::exists(DepthFrame(seq, 3)));
  EXPECT_TRUE(fs::exists(seq / "rgb" / "000002.png"));
  const nlohmann::json gt = ReadJson(seq / "gt" / "gt.json");
  EXPECT_TRUE(gt["interrupted"].get<bool>());
  EXPECT_EQ(gt["frames_planned"].get<int>(), 10);
  EXPECT_EQ(gt["frames"].size(), 3u);
  EXPECT_EQ(ReadJson(seq / "landmarks.json")["frames"].size(), 3u);
  const ProgramRun fit = RunBodies("fit " + seq.string() + " --out " + (dir / "r").string() +
                                   " --track-only --no-landmarks");
  ASSERT_EQ(fit.status, 0) << fit.err;
  EXPECT_EQ(ReadJson(dir / "r" / "result.json")["frames"].size(), 3u);
}

// A write that fails on a good request (a file size limit: ulimit -f, in 512-byte blocks under
// sh, EFBIG once SIGXFSZ is ignored) is one line naming the file and the system's reason, exit
// 1, and leaves nothing behind: no result, no staging folder.
TEST(Reliability, AWriteErrorIsOneLineExitOneAndLeavesNothing) {
  UniqueFolder dir;
  const fs::path seq = dir / "seq";
  ASSERT_EQ(RunBodies("simulate --out " + seq.string() + " --frames 3 --no-rgb --seed 4").status,
            0);
  const auto before = TreeOf(dir.path());
  const fs::path out = dir / "result";
  const ProgramRun fit = RunBodies(
      "fit " + seq.string() + " --out " + out.string() + " --track-only", "ulimit -f 64;");
  EXPECT_EQ(fit.status, 1) << fit.err;
  EXPECT_EQ(LineCount(fit.err), 1) << fit.err;
  EXPECT_NE(fit.err.find("write failed: File too large"), std::string::npos) << fit.err;
  EXPECT_NE(fit.err.find(dir.path().string()), std::string::npos) << fit.err;
  EXPECT_EQ(TreeOf(dir.path()), before);

  const ProgramRun sim = RunBodies(
      "simulate --out " + (dir / "seq2").string() + " --frames 2 --no-rgb", "ulimit -f 64;");
  EXPECT_EQ(sim.status, 1) << sim.err;
  EXPECT_EQ(LineCount(sim.err), 1) << sim.err;
  EXPECT_NE(sim.err.find("File too large"), std::string::npos) << sim.err;
  EXPECT_EQ(TreeOf(dir.path()), before);
}

}  // namespace
