// The person leaves the view and comes back, or someone crossing in front hides them (issue 23
// item 5): the frames without them are reported lost and give the shape nothing, and tracking
// starts again soon after they are back in view. The default model's mean subject, tracked with
// its true shape (--track-only: a tracked() false frame is never used for the shape, by
// RejectionReason), walking in place facing the camera and sideways fast, one landmark mode per
// situation, so that the tests stay short;
// scripts/eval_situations.sh measures both modes at walking speed with the shape fitted.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/sequence.h"
#include "model/default_model.h"
#include "pipeline/fit_session.h"
#include "sim/simulator.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

constexpr double kAbsentShare = 0.25;  // as PresenceEvaluation
constexpr double kPresentShare = 0.95;
constexpr double kTrackedCm = 5.0;
constexpr int kReacquireFrames = 15;  // the bound

SimulatorOptions SmallSequence(int frames) {
  SimulatorOptions o;
  o.seed = 7;
  o.frames = frames;
  o.rgb = false;
  o.subject.kind = "mean";
  o.motion = "walk";  // facing the camera, as someone who steps out of view and back
  o.walk_speed_mps = 3.0;
  o.away_s = 0.5;
  return o;
}

struct Outcome {
  int absent = 0, absent_lost = 0, absent_used = 0;
  std::vector<int> reacquire;  // per return: frames until tracked within kTrackedCm, -1 never
};

// Fits `dir` (shape and pose) and scores it against gt.json's subject_visible and joints.
Outcome FitAndScore(const BodyModel& model, const std::string& dir, bool landmarks) {
  SequenceReader reader(dir);
  FitSessionOptions options;
  options.use_landmarks = landmarks;
  options.fixed_shape = Eigen::VectorXd::Zero(model.num_shapes());
  const FitResult fit = FitSequence(model, reader, options);
  std::ifstream in(dir + "/gt/gt.json");
  const nlohmann::json gt = nlohmann::json::parse(in);
  Outcome out;
  bool absent_before = false;
  for (std::size_t f = 0; f < fit.frames.size(); ++f) {
    const nlohmann::json& truth = gt["frames"][f];
    const double visible = truth["subject_visible"].get<double>();
    const FitFrame& frame = fit.frames[f];
    if (visible < kAbsentShare) {
      ++out.absent;
      out.absent_lost += !frame.summary.tracked();
      out.absent_used += frame.used_for_shape;
      absent_before = true;
    } else if (visible >= kPresentShare && absent_before) {
      absent_before = false;
      int delay = -1;
      for (std::size_t g = f; g < fit.frames.size() && delay < 0; ++g) {
        double error_cm = 0;
        for (std::size_t j = 0; j < model.landmarks.size(); ++j) {
          const std::vector<double> p =
              gt["frames"][g]["joints_camera"][model.landmarks[j].name].get<std::vector<double>>();
          error_cm +=
              100 * (fit.frames[g].joints_camera[j] - Eigen::Vector3d(p[0], p[1], p[2])).norm();
        }
        error_cm /= static_cast<double>(model.landmarks.size());
        if (fit.frames[g].summary.tracked() && error_cm <= kTrackedCm)
          delay = static_cast<int>(g - f);
      }
      out.reacquire.push_back(delay);
    }
  }
  return out;
}

void ExpectLostAndFoundAgain(const Outcome& o, int min_absent) {
  EXPECT_GE(o.absent, min_absent);
  EXPECT_EQ(o.absent_lost, o.absent) << "frames without the person reported tracked";
  EXPECT_EQ(o.absent_used, 0) << "frames without the person used for the shape";
  ASSERT_EQ(o.reacquire.size(), 1u);
  EXPECT_GE(o.reacquire[0], 0) << "never tracked again";
  EXPECT_LE(o.reacquire[0], kReacquireFrames);
}

TEST(Presence, APersonWhoWalksOutAndBackIsLostThenFoundAgain) {
  const testing::TempFolder folder;
  const BodyModel& model = DefaultBodyModel();
  SimulatorOptions o = SmallSequence(84);
  o.leave_at_frame = 3;
  const std::string dir = folder.File("leave");
  SimulateSequence(model, "default", o, dir);
  ExpectLostAndFoundAgain(FitAndScore(model, dir, /*landmarks=*/true), 10);
}

TEST(Presence, SomeoneCrossingInFrontIsNotTrackedInsteadOfThePerson) {
  const testing::TempFolder folder;
  const BodyModel& model = DefaultBodyModel();
  SimulatorOptions o = SmallSequence(50);
  o.cross_at_frame = 3;
  const std::string dir = folder.File("cross");
  SimulateSequence(model, "default", o, dir);
  ExpectLostAndFoundAgain(FitAndScore(model, dir, /*landmarks=*/false), 1);
}

// The simulator's side of it: gt says how much of the subject is in view, and the simulated
// skeleton tracker reports no joint while they are out of it.
TEST(Presence, TheSimulatorRecordsVisibilityAndDropsUnseenLandmarks) {
  const testing::TempFolder folder;
  const BodyModel& model = DefaultBodyModel();
  SimulatorOptions o = SmallSequence(40);
  o.leave_at_frame = 0;
  const std::string dir = folder.File("leave");
  SimulateSequence(model, "default", o, dir);
  std::ifstream in(dir + "/gt/gt.json");
  const nlohmann::json gt = nlohmann::json::parse(in);
  SequenceReader reader(dir);
  EXPECT_DOUBLE_EQ(gt["frames"][0]["subject_visible"].get<double>(), 1.0);
  int away = 0;
  for (int f = 0; f < o.frames; ++f) {
    if (gt["frames"][f]["subject_visible"].get<double>() > 0) continue;
    ++away;
    EXPECT_EQ(gt["frames"][f]["subject_pixels"].get<int>(), 0);
    const LandmarksFrame* frame = reader.landmarks().FindFrame(f);
    ASSERT_NE(frame, nullptr);
    for (const auto& p : frame->positions) EXPECT_FALSE(p.has_value()) << "frame " << f;
  }
  // 2.4 m out at 0.1 m per frame, 15 frames away: about 15 frames wholly out of view.
  EXPECT_GE(away, 12);
  EXPECT_GT(std::abs(gt["frames"][30]["side_offset_m"].get<double>()), 2.0);
}

}  // namespace
}  // namespace bodies
