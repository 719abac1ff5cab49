// The ablation of the paper's Fig. 13 as a test: a short simulated sequence is tracked with the
// true shape and every term, then once without the surface term (Eq. 2) and once without the
// contour term (Eq. 3); taking either term away must make the mean 3D joint error against the
// ground truth worse by a clear margin. bench/track_table2 prints the full ablation table
// (prior, smoothness, with and without landmarks) at 640x480.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/json_file.h"
#include "model/default_model.h"
#include "pipeline/evaluation.h"
#include "pipeline/session.h"
#include "sim/simulator.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

// Quarter-area Kinect (320x240, intrinsics halved), 1.3 s of the default model raising its left
// arm: the hand and forearm leave the torso's outline, where the contour term acts, and the
// body's own surface holds the rest.
constexpr int kFrames = 40;
constexpr int kWidth = 320;
constexpr int kHeight = 240;
constexpr double kIntrinsicsScale = 0.5;
constexpr std::uint64_t kSeed = 3;
constexpr double kCentimetresPerMetre = 100.0;
constexpr double kP95 = 95.0;

// Margins by which each ablation must raise the joint error (cm), about half the differences
// measured on this sequence (Release): all terms mean 1.14, p95 1.96; no surface mean 2.39;
// no contour mean 1.31, p95 3.01. With landmarks the contour term mostly fixes the worst frames
// (a hand off its outline, paper Fig. 13c): over seeds 1-7 it lowered the p95 by 0.2-1.0 cm but
// the mean by only 0.0-0.17 cm, so its mean margin is small and its p95 margin carries the test.
constexpr double kSurfaceMeanMarginCm = 0.6;
constexpr double kContourMeanMarginCm = 0.05;
constexpr double kContourP95MarginCm = 0.5;
// The reference itself must track (each test checks it first, since CTest runs every test in a
// process of its own): a broken tracker makes every ablation look alike.
constexpr double kMaxMeanErrorCm = 2.0;

fs::path SequenceFolder() {
  return fs::temp_directory_path() / ("bodies_ablation_test_" + std::to_string(::getpid()));
}

const std::string& Sequence() {
  static const std::string folder = [] {
    const fs::path dir = SequenceFolder();
    fs::remove_all(dir);
    SimulatorOptions o;
    o.seed = kSeed;
    o.frames = kFrames;
    o.motion = "arms";
    o.rgb = false;
    const PinholeCamera kinect;
    o.camera.width = kWidth;
    o.camera.height = kHeight;
    o.camera.fx = kinect.fx * kIntrinsicsScale;
    o.camera.fy = kinect.fy * kIntrinsicsScale;
    // Pixel centres: the centre of pixel 0 stays at 0 (cx' = (cx + 0.5) s - 0.5).
    o.camera.cx = (kinect.cx + 0.5) * kIntrinsicsScale - 0.5;
    o.camera.cy = (kinect.cy + 0.5) * kIntrinsicsScale - 0.5;
    SimulateSequence(DefaultBodyModel(), "default", o, dir.string());
    std::atexit([] { fs::remove_all(SequenceFolder()); });
    return dir.string();
  }();
  return folder;
}

struct JointErrors {
  double mean_cm = 0;
  double p95_cm = 0;
};

// Tracks the sequence with the true shape and scores the 15 tracker joints of every frame.
JointErrors TrackAndScore(const TrackingSessionOptions& options) {
  const BodyModel& model = DefaultBodyModel();
  SequenceReader reader(Sequence());
  const Eigen::VectorXd shape = ShapeFromGroundTruth(model, Sequence());
  const nlohmann::json gt =
      ReadJsonFile((fs::path(Sequence()) / "gt" / "gt.json").string(), "ground truth");
  std::vector<double> errors_cm;
  TrackSequence(model, shape, reader, options, [&](const TrackedFrame& frame) {
    const nlohmann::json& joints = gt["frames"][frame.index]["joints_camera"];
    for (std::size_t j = 0; j < model.landmarks.size(); ++j) {
      const auto truth = joints[model.landmarks[j].name].get<std::vector<double>>();
      const Eigen::Vector3d error =
          frame.joints_camera[j] - Eigen::Vector3d(truth[0], truth[1], truth[2]);
      errors_cm.push_back(kCentimetresPerMetre * error.norm());
    }
  });
  EXPECT_EQ(errors_cm.size(), model.landmarks.size() * kFrames);
  return {Mean(errors_cm), Percentile(errors_cm, kP95)};
}

JointErrors Report(const char* label, const JointErrors& errors) {
  std::printf("%-12s mean %.2f cm  p95 %.2f cm\n", label, errors.mean_cm, errors.p95_cm);
  return errors;
}

// Every term, with landmarks: the reference both ablations are compared with.
const JointErrors& AllTerms() {
  static const JointErrors errors = Report("all terms", TrackAndScore({}));
  return errors;
}

TEST(Ablation, WithoutSurfaceTermJointErrorGrows) {
  TrackingSessionOptions options;
  options.tracker.use_surface = false;
  ASSERT_LT(AllTerms().mean_cm, kMaxMeanErrorCm);
  const JointErrors without = Report("no surface", TrackAndScore(options));
  EXPECT_GT(without.mean_cm, AllTerms().mean_cm + kSurfaceMeanMarginCm);
}

TEST(Ablation, WithoutContourTermJointErrorGrows) {
  TrackingSessionOptions options;
  options.tracker.use_contour = false;
  ASSERT_LT(AllTerms().mean_cm, kMaxMeanErrorCm);
  const JointErrors without = Report("no contour", TrackAndScore(options));
  EXPECT_GT(without.mean_cm, AllTerms().mean_cm + kContourMeanMarginCm);
  EXPECT_GT(without.p95_cm, AllTerms().p95_cm + kContourP95MarginCm);
}

}  // namespace
}  // namespace bodies
