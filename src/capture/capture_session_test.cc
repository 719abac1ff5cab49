#include "capture/capture_session.h"

#include <gtest/gtest.h>

#include <condition_variable>
#include <filesystem>
#include <mutex>

#include "core/error.h"
#include "io/sequence.h"
#include "testing/input_error.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

// `frames` frames of 8x6 pixels, frame f all 1000 + f mm; optionally holds each frame until
// the test releases it.
class ScriptedSource final : public DepthSource {
 public:
  explicit ScriptedSource(int frames) : frames_(frames) {
    info_.camera.width = 8;
    info_.camera.height = 6;
    info_.camera.fx = info_.camera.fy = 575.8;
    info_.camera.cx = 3.5;
    info_.camera.cy = 2.5;
  }
  const SequenceInfo& info() const override { return info_; }
  std::string name() const override { return "scripted"; }
  bool Next(Image<std::uint16_t>& depth) override {
    if (served_ == frames_) {
      std::lock_guard<std::mutex> lock(mutex_);
      ended_ = true;
      ended_signal_.notify_all();
      return false;
    }
    depth.Resize(8, 6, static_cast<std::uint16_t>(1000 + served_));
    ++served_;
    return true;
  }
  void WaitForEnd() {
    std::unique_lock<std::mutex> lock(mutex_);
    ended_signal_.wait(lock, [&] { return ended_; });
  }

 private:
  SequenceInfo info_;
  int frames_;
  int served_ = 0;
  std::mutex mutex_;
  std::condition_variable ended_signal_;
  bool ended_ = false;
};

TEST(RecordSequence, WritesEveryFrameWithTheSourcesIntrinsics) {
  testing::TempFolder temp;
  ScriptedSource source(4);
  const CaptureSummary summary = RecordSequence(source, temp.File("seq"), {});
  EXPECT_EQ(summary.frames, 4);
  SequenceReader reader(temp.File("seq"));
  EXPECT_EQ(reader.num_frames(), 4);
  EXPECT_EQ(reader.info().camera.fx, 575.8);
  EXPECT_EQ(reader.info().depth_scale, 0.001);
  EXPECT_FALSE(reader.info().has_rgb());
  Image<std::uint16_t> depth;
  for (int f = 0; f < 4; ++f) {
    reader.ReadDepth(f, depth);
    EXPECT_EQ(depth(7, 5), 1000 + f);
  }
}

TEST(RecordSequence, AStopKeepsTheFramesSoFar) {
  testing::TempFolder temp;
  ScriptedSource source(10);
  int frames = 0;
  CaptureOptions options;
  options.on_frame = [&](int done) { frames = done; };
  options.stop_requested = [&] { return frames == 3; };
  const CaptureSummary summary = RecordSequence(source, temp.File("seq"), options);
  EXPECT_TRUE(summary.stopped);
  EXPECT_EQ(SequenceReader(temp.File("seq")).num_frames(), 3);
}

TEST(RecordSequence, NoFrameIsAnErrorAndWritesNothing) {
  testing::TempFolder temp;
  ScriptedSource source(0);
  const std::string error = testing::ErrorOf([&] { RecordSequence(source, temp.File("seq"), {}); });
  EXPECT_NE(error.find("sent no depth frame"), std::string::npos) << error;
  EXPECT_TRUE(temp.Empty());  // no staging folder left either
}

// The capture runs ahead of a consumer that takes nothing until the camera is done: it gets the
// newest frame, every other one is dropped, and the recording still has them all.
TEST(LiveCapture, ASlowConsumerGetsTheNewestFrameAndTheRecordingAll) {
  testing::TempFolder temp;
  ScriptedSource source(6);
  LiveCaptureOptions options;
  options.record = temp.File("rec");
  LiveCapture capture(source, options);
  source.WaitForEnd();
  Image<std::uint16_t> depth;
  ASSERT_TRUE(capture.Take(depth));
  EXPECT_EQ(capture.last_index(), 5);
  EXPECT_EQ(depth(0, 0), 1005);
  EXPECT_FALSE(capture.Take(depth));
  capture.Finish();
  const FrameCounts counts = capture.counts();
  EXPECT_EQ(counts.pushed, 6);
  EXPECT_EQ(counts.taken, 1);
  EXPECT_EQ(counts.dropped, 5);
  EXPECT_EQ(SequenceReader(temp.File("rec")).num_frames(), 6);
}

TEST(LiveCapture, MaxFramesEndsTheCapture) {
  ScriptedSource source(100);
  LiveCaptureOptions options;
  options.max_frames = 3;
  LiveCapture capture(source, options);
  Image<std::uint16_t> depth;
  int taken = 0;
  while (capture.Take(depth)) ++taken;
  capture.Finish();
  EXPECT_EQ(capture.counts().pushed, 3);
  EXPECT_EQ(capture.counts().taken, taken);
  EXPECT_EQ(capture.counts().taken + capture.counts().dropped, 3);
}

}  // namespace
}  // namespace bodies
