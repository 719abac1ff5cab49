#include "capture/capture_session.h"

#include <limits>
#include <utility>

#include "core/error.h"

namespace bodies {

SequenceRecorder::SequenceRecorder(const std::string& folder, const SequenceInfo& info,
                                   int max_frames)
    : folder_(folder), staged_(folder, "sequence.json") {
  SequenceInfo recorded = info;
  recorded.depth_pattern = "depth/%06d.png";
  recorded.rgb_pattern.clear();
  recorded.landmarks.clear();
  // An upper bound until Publish() writes the count recorded.
  recorded.frames = max_frames > 0 ? max_frames : std::numeric_limits<int>::max();
  writer_.emplace(staged_.path().string(), recorded);
}

void SequenceRecorder::Add(const Image<std::uint16_t>& depth) {
  writer_->WriteDepth(frames_, depth);
  ++frames_;
}

void SequenceRecorder::Publish() {
  if (frames_ == 0) ThrowInputError(folder_, "no frame was captured: nothing written");
  writer_->Truncate(frames_);
  staged_.Publish();
}

CaptureSummary RecordSequence(DepthSource& source, const std::string& folder,
                              const CaptureOptions& options) {
  SequenceRecorder recorder(folder, source.info(), options.max_frames);
  CaptureSummary summary;
  Image<std::uint16_t> depth;
  while (options.max_frames == 0 || summary.frames < options.max_frames) {
    if (options.stop_requested && options.stop_requested()) {
      summary.stopped = true;
      break;
    }
    if (!source.Next(depth)) break;
    recorder.Add(depth);
    ++summary.frames;
    if (options.on_frame) options.on_frame(summary.frames);
  }
  if (summary.frames == 0)
    ThrowInputError(source.name(), "sent no depth frame: nothing written to " + folder);
  recorder.Publish();
  return summary;
}

LiveCapture::LiveCapture(DepthSource& source, const LiveCaptureOptions& options)
    : source_(source), options_(options), buffer_(options.buffer_frames) {
  if (!options_.record.empty())
    recorder_.emplace(options_.record, source_.info(), options_.max_frames);
  thread_ = std::thread([this] { Run(); });
}

LiveCapture::~LiveCapture() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void LiveCapture::Run() {
  BufferedFrame frame;
  try {
    for (int f = 0; options_.max_frames == 0 || f < options_.max_frames; ++f) {
      if (stop_ || (options_.stop_requested && options_.stop_requested())) break;
      if (!source_.Next(frame.depth)) break;
      frame.index = f;
      if (recorder_) recorder_->Add(frame.depth);
      buffer_.Push(frame);
    }
  } catch (...) {
    error_ = std::current_exception();
  }
  buffer_.Close();
}

bool LiveCapture::Take(Image<std::uint16_t>& depth) {
  if (!buffer_.Take(taken_)) return false;
  std::swap(depth, taken_.depth);  // the caller's old buffer goes back to the buffer's spares
  return true;
}

void LiveCapture::Finish() {
  if (finished_) return;
  finished_ = true;
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (error_) std::rethrow_exception(error_);
  if (recorder_) recorder_->Publish();
}

FrameCounts LiveCapture::counts() const {
  FrameCounts counts = buffer_.counts();
  if (finished_) counts.dropped = counts.pushed - counts.taken;
  return counts;
}

}  // namespace bodies
