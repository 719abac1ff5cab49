#pragma once

// The hand-over between a camera's capture thread and a consumer that may be slower (the live
// fit): a small bounded buffer where the consumer always takes the newest frame and every older
// one waiting is dropped and counted, so a slow consumer skips frames instead of falling ever
// further behind the camera. Frame buffers are recycled: no allocation once warm.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <vector>

#include "core/image.h"

namespace bodies {

struct BufferedFrame {
  int index = 0;  // the capture's frame number (0, 1, ...)
  Image<std::uint16_t> depth;
};

struct FrameCounts {
  int pushed = 0;   // frames the capture handed over
  int taken = 0;    // frames the consumer took
  int dropped = 0;  // frames replaced by a newer one before the consumer came
};

class NewestFrameBuffer {
 public:
  // Holds at most `capacity` (>= 1) frames; pushing one more drops the oldest.
  explicit NewestFrameBuffer(int capacity = 2);

  // Capture side: swaps `frame` in (and gets a recycled buffer back in it).
  void Push(BufferedFrame& frame);
  // No more frames will come; a waiting Take() returns.
  void Close();
  // Consumer side: waits for a frame, swaps the newest into `frame` and drops the older ones.
  // False once closed and empty.
  bool Take(BufferedFrame& frame);

  FrameCounts counts() const;

 private:
  const int capacity_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<BufferedFrame> waiting_;  // oldest first
  std::vector<BufferedFrame> spare_;   // recycled buffers
  bool closed_ = false;
  FrameCounts counts_;
};

}  // namespace bodies
