#include "capture/newest_frame_buffer.h"

#include <utility>

namespace bodies {

NewestFrameBuffer::NewestFrameBuffer(int capacity) : capacity_(capacity) {
  BODIES_CHECK(capacity >= 1, "a frame buffer holds at least one frame");
}

void NewestFrameBuffer::Push(BufferedFrame& frame) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    BODIES_CHECK(!closed_, "push after close");
    BufferedFrame slot;
    if (!spare_.empty()) {
      slot = std::move(spare_.back());
      spare_.pop_back();
    }
    std::swap(slot, frame);
    waiting_.push_back(std::move(slot));
    ++counts_.pushed;
    if (static_cast<int>(waiting_.size()) > capacity_) {
      spare_.push_back(std::move(waiting_.front()));
      waiting_.pop_front();
      ++counts_.dropped;
    }
  }
  ready_.notify_one();
}

void NewestFrameBuffer::Close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  ready_.notify_all();
}

bool NewestFrameBuffer::Take(BufferedFrame& frame) {
  std::unique_lock<std::mutex> lock(mutex_);
  ready_.wait(lock, [&] { return closed_ || !waiting_.empty(); });
  if (waiting_.empty()) return false;
  while (waiting_.size() > 1) {
    spare_.push_back(std::move(waiting_.front()));
    waiting_.pop_front();
    ++counts_.dropped;
  }
  std::swap(frame, waiting_.front());
  spare_.push_back(std::move(waiting_.front()));
  waiting_.pop_front();
  ++counts_.taken;
  return true;
}

FrameCounts NewestFrameBuffer::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

}  // namespace bodies
