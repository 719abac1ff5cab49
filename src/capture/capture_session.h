#pragma once

// Recording a depth source into a bodies-seq/1 sequence (`bodies capture`), and the capture
// thread of a live fit (`bodies fit --live`): it reads the camera at the camera's pace, records
// every frame when asked, and hands frames to the fit through a NewestFrameBuffer, so a fit
// slower than the camera drops frames (counted) instead of lagging.

#include <atomic>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "capture/depth_source.h"
#include "capture/newest_frame_buffer.h"
#include "core/atomic_file.h"
#include "io/sequence.h"

namespace bodies {

// A sequence written frame by frame into a staged folder (core/atomic_file.h): nothing appears
// at `folder` until Publish(), which gives sequence.json the frame count recorded.
class SequenceRecorder {
 public:
  // InputError naming `folder` when it cannot be staged (see StagedFolder; only a previous
  // sequence, with its sequence.json, is replaced). `max_frames` 0: no limit.
  SequenceRecorder(const std::string& folder, const SequenceInfo& info, int max_frames);

  void Add(const Image<std::uint16_t>& depth);
  int frames() const { return frames_; }
  // InputError naming the folder when no frame was added (nothing is written).
  void Publish();

 private:
  std::string folder_;
  StagedFolder staged_;
  std::optional<SequenceWriter> writer_;
  int frames_ = 0;
};

struct CaptureOptions {
  int max_frames = 0;                    // stop after N frames (0: when the stream ends)
  std::function<bool()> stop_requested;  // polled after each frame (SIGINT, SIGTERM)
  std::function<void(int frames)> on_frame;
};

struct CaptureSummary {
  int frames = 0;
  bool stopped = false;  // stop_requested ended it (not the stream's end or max_frames)
};

// Records `source` into `folder` (SequenceRecorder): InputError naming the source when it sent
// no frame before it ended or was stopped.
CaptureSummary RecordSequence(DepthSource& source, const std::string& folder,
                              const CaptureOptions& options);

struct LiveCaptureOptions {
  int max_frames = 0;                    // 0: until the stream ends or Finish()
  std::string record;                    // a sequence folder to record into ("" none)
  int buffer_frames = 2;                 // NewestFrameBuffer capacity
  std::function<bool()> stop_requested;  // polled after each frame (SIGINT, SIGTERM)
};

// The capture thread of a live fit; starts on construction.
class LiveCapture {
 public:
  LiveCapture(DepthSource& source, const LiveCaptureOptions& options);
  ~LiveCapture();  // stops and joins the thread (nothing is published)
  LiveCapture(const LiveCapture&) = delete;
  LiveCapture& operator=(const LiveCapture&) = delete;

  const SequenceInfo& info() const { return source_.info(); }
  std::string name() const { return source_.name(); }
  // The newest frame (depth only, see NewestFrameBuffer::Take); false once the capture ended
  // and every frame was taken or dropped.
  bool Take(Image<std::uint16_t>& depth);
  // Stops the capture, joins it, rethrows its error (InputError from the camera), and
  // publishes the recording. After it, counts() is final: pushed = captured, taken = tracked,
  // dropped = every other captured frame (those still waiting when the consumer stopped, too).
  void Finish();
  FrameCounts counts() const;
  // The capture's frame number (0, 1, ...) of the frame Take() returned last.
  int last_index() const { return taken_.index; }

 private:
  void Run();

  DepthSource& source_;
  LiveCaptureOptions options_;
  std::optional<SequenceRecorder> recorder_;
  NewestFrameBuffer buffer_;
  BufferedFrame taken_;
  std::atomic<bool> stop_{false};
  std::exception_ptr error_;
  std::thread thread_;
  bool finished_ = false;
};

}  // namespace bodies
