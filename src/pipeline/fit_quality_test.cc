#include "pipeline/fit_quality.h"

#include <gtest/gtest.h>

#include <vector>

#include "core/error.h"

namespace bodies {
namespace {

// A frame as a well tracked simulated one scores (docs/2026-12-19-fit-quality.md): most of the
// render on the mask, most of the mask explained, used for the shape.
FitFrame GoodFrame(int index) {
  FitFrame frame;
  frame.index = index;
  frame.summary.overlap = 0.97;
  frame.summary.coverage = 0.95;
  frame.summary.explained = 0.93;
  frame.summary.reliable = true;
  frame.used_for_shape = true;
  return frame;
}

std::vector<FitFrame> GoodFrames(int count) {
  std::vector<FitFrame> frames;
  for (int f = 0; f < count; ++f) frames.push_back(GoodFrame(f));
  return frames;
}

void Lose(FitFrame& frame) {
  frame.summary.recovery_attempted = true;
  frame.summary.recovered = false;
  frame.summary.failure_reason = "overlap below min_overlap";
  frame.summary.overlap = 0.3;
  frame.summary.explained = 0.2;
  frame.used_for_shape = false;
  frame.reason = "tracking failed: overlap below min_overlap";
}

bool AnyReasonMentions(const FitQuality& quality, const std::string& words) {
  for (const std::string& reason : quality.reasons)
    if (reason.find(words) != std::string::npos) return true;
  return false;
}

TEST(FitQuality, AllFramesTrackedAndExplainedIsGood) {
  const std::vector<FitFrame> frames = GoodFrames(20);
  const FitQuality quality = AssessFitQuality(frames, /*shape_fitted=*/true);
  EXPECT_EQ(quality.verdict, FitVerdict::kGood);
  EXPECT_TRUE(quality.reasons.empty());
  EXPECT_EQ(quality.frames, 20);
  EXPECT_EQ(quality.frames_tracked, 20);
  EXPECT_EQ(quality.frames_lost, 0);
  EXPECT_EQ(quality.frames_rejected, 0);
  EXPECT_EQ(quality.frames_border_cut, 0);
  EXPECT_DOUBLE_EQ(quality.explained_median, 0.93);
  EXPECT_DOUBLE_EQ(quality.overlap_median, 0.97);
  EXPECT_EQ(quality.BriefReport(), "good: 20 of 20 frames tracked, 93 % of the person explained");
}

// The track on a chair: every frame "tracked", the render on the mask, but the model
// explains 14 % of the mask's pixels.
TEST(FitQuality, AChairTrackExplainingFourteenPercentFails) {
  std::vector<FitFrame> frames = GoodFrames(30);
  for (FitFrame& frame : frames) frame.summary.explained = 0.14;
  const FitQuality quality = AssessFitQuality(frames, true);
  EXPECT_EQ(quality.verdict, FitVerdict::kFailed);
  ASSERT_EQ(quality.reasons.size(), 1u);
  EXPECT_NE(quality.reasons[0].find("explains only 14 %"), std::string::npos) << quality.reasons[0];
  EXPECT_EQ(quality.frames_tracked, 30);
}

TEST(FitQuality, MostFramesLostFails) {
  std::vector<FitFrame> frames = GoodFrames(10);
  for (int f = 0; f < 8; ++f) Lose(frames[static_cast<std::size_t>(f)]);
  const FitQuality quality = AssessFitQuality(frames, true);
  EXPECT_EQ(quality.verdict, FitVerdict::kFailed);
  EXPECT_EQ(quality.frames_tracked, 2);
  EXPECT_TRUE(AnyReasonMentions(quality, "only 2 of 10 frames were tracked"));
  // The explained median is over the 2 tracked frames only.
  EXPECT_DOUBLE_EQ(quality.explained_median, 0.93);
}

// The tracker's "failed, not recovered" flag alone is no loss: on simulated turns it marks some
// 7-17 % of the frames, tracked within 1-2 cm, whose model explains the mask as well as others.
TEST(FitQuality, UnrecoveredFramesThatExplainTheMaskAreTracked) {
  std::vector<FitFrame> frames = GoodFrames(10);
  for (int f = 0; f < 3; ++f) {
    FitFrame& frame = frames[static_cast<std::size_t>(f)];
    Lose(frame);
    frame.summary.explained = 0.88;
  }
  const FitQuality quality = AssessFitQuality(frames, /*shape_fitted=*/false);
  EXPECT_EQ(quality.verdict, FitVerdict::kGood);
  EXPECT_EQ(quality.frames_unrecovered, 3);
  EXPECT_EQ(quality.frames_lost, 0);
  EXPECT_EQ(quality.frames_tracked, 10);
}

TEST(FitQuality, TwentyPercentLostIsDoubtful) {
  std::vector<FitFrame> frames = GoodFrames(20);
  for (int f = 5; f < 9; ++f) Lose(frames[static_cast<std::size_t>(f)]);
  const FitQuality quality = AssessFitQuality(frames, true);
  EXPECT_EQ(quality.verdict, FitVerdict::kDoubtful);
  EXPECT_EQ(quality.frames_lost, 4);
  EXPECT_EQ(quality.frames_tracked, 16);
  EXPECT_EQ(quality.frames_rejected, 4);
  EXPECT_EQ(quality.rejected_reasons.at("tracking failed: overlap below min_overlap"), 4);
  EXPECT_TRUE(AnyReasonMentions(quality, "4 of 20 frames were lost"));
  // 4 of 20 rejected is within max_rejected_fraction: the lost frames are one reason, not two.
  EXPECT_EQ(quality.reasons.size(), 1u);
  EXPECT_EQ(quality.BriefReport(),
            "doubtful: 16 of 20 frames tracked, 93 % of the person explained (1 reason)");
}

TEST(FitQuality, ABorderCutPersonIsDoubtfulWithThatReason) {
  std::vector<FitFrame> frames = GoodFrames(20);
  for (int f = 0; f < 3; ++f) frames[static_cast<std::size_t>(f)].border_cut = true;
  const FitQuality quality = AssessFitQuality(frames, true);
  EXPECT_EQ(quality.verdict, FitVerdict::kDoubtful);
  EXPECT_EQ(quality.frames_border_cut, 3);
  ASSERT_EQ(quality.reasons.size(), 1u);
  EXPECT_NE(quality.reasons[0].find("left, right or bottom edge of the image in 3 of 20 frames"),
            std::string::npos)
      << quality.reasons[0];
  // One frame of 20 (5 %) is not a cut person yet.
  frames = GoodFrames(20);
  frames[0].border_cut = true;
  EXPECT_EQ(AssessFitQuality(frames, true).verdict, FitVerdict::kGood);
}

TEST(FitQuality, MiddlingExplainedShareIsDoubtful) {
  std::vector<FitFrame> frames = GoodFrames(10);
  for (FitFrame& frame : frames) frame.summary.explained = 0.6;
  const FitQuality quality = AssessFitQuality(frames, true);
  EXPECT_EQ(quality.verdict, FitVerdict::kDoubtful);
  EXPECT_TRUE(AnyReasonMentions(quality, "explains only 60 %"));
}

TEST(FitQuality, RejectedFramesAreCountedByKind) {
  std::vector<FitFrame> frames = GoodFrames(10);
  for (int f = 0; f < 3; ++f) {
    frames[static_cast<std::size_t>(f)].used_for_shape = false;
    frames[static_cast<std::size_t>(f)].reason = "overlap below min_frame_overlap";
  }
  frames[3].used_for_shape = false;
  frames[3].reason = "no usable modelling constraints";
  const FitQuality quality = AssessFitQuality(frames, true);
  EXPECT_EQ(quality.verdict, FitVerdict::kDoubtful);
  EXPECT_EQ(quality.frames_rejected, 4);
  EXPECT_EQ(quality.rejected_reasons.size(), 2u);
  EXPECT_EQ(quality.rejected_reasons.at("overlap below min_frame_overlap"), 3);
  EXPECT_TRUE(AnyReasonMentions(quality,
                                "4 of 10 frames were not used for the shape (1 no usable "
                                "modelling constraints, 3 overlap below min_frame_overlap)"));
}

// --track-only uses no frame for the shape by design: that is no reason for doubt.
TEST(FitQuality, AFixedShapeTrackRejectsNoFrame) {
  std::vector<FitFrame> frames = GoodFrames(10);
  for (FitFrame& frame : frames) {
    frame.used_for_shape = false;
    frame.reason = "track only";
  }
  const FitQuality quality = AssessFitQuality(frames, /*shape_fitted=*/false);
  EXPECT_EQ(quality.verdict, FitVerdict::kGood);
  EXPECT_EQ(quality.frames_rejected, 0);
  EXPECT_TRUE(quality.rejected_reasons.empty());
}

TEST(FitQuality, NoFramesFail) {
  const FitQuality quality = AssessFitQuality({}, true);
  EXPECT_EQ(quality.verdict, FitVerdict::kFailed);
  EXPECT_EQ(quality.explained_median, 0.0);
}

TEST(FitQuality, OptionsOutsideTheUnitIntervalAreRejected) {
  FitQualityOptions options;
  options.max_lost_fraction = 1.5;
  EXPECT_THROW(options.Check(), InputError);
  options = {};
  options.min_explained = 0.9;  // above good_explained
  EXPECT_THROW(options.Check(), InputError);
  EXPECT_NO_THROW(FitQualityOptions{}.Check());
}

// fit_session's per-frame border_cut flag (beside ReachesTopEdge's tests in fit_session_test).
TEST(FitQuality, ReachesSideOrBottomEdgeNeedsAPartOfAnEdge) {
  Image<std::uint8_t> mask(100, 50, 0);
  for (int y = 0; y < 49; ++y) mask(50, y) = 255;  // inside, touching only the top row
  EXPECT_FALSE(ReachesSideOrBottomEdge(mask));
  mask(0, 20) = 255;  // one pixel of the left column: bleed (2 % of 50 is 1 pixel: reached)
  EXPECT_TRUE(ReachesSideOrBottomEdge(mask));
  EXPECT_FALSE(ReachesSideOrBottomEdge(mask, 0.05));
  mask(0, 20) = 0;
  for (int y = 10; y < 13; ++y) mask(99, y) = 255;  // the right column, 3 of 50 = 6 %
  EXPECT_TRUE(ReachesSideOrBottomEdge(mask, 0.05));
  for (int y = 10; y < 13; ++y) mask(99, y) = 0;
  for (int x = 10; x < 15; ++x) mask(x, 49) = 255;  // the bottom row, 5 % of 100
  EXPECT_TRUE(ReachesSideOrBottomEdge(mask, 0.05));
  EXPECT_FALSE(ReachesSideOrBottomEdge(mask, 0.06));
  EXPECT_FALSE(ReachesSideOrBottomEdge(Image<std::uint8_t>(100, 50, 0), 0.0));
}

}  // namespace
}  // namespace bodies
