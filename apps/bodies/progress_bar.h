#pragma once

// A one-line progress bar on stderr ("simulate [#####.....] 120/300  41.2 frames/s  ETA 4 s"),
// redrawn at most 10 times a second, only when stderr is a terminal (logs and tests stay clean).

#include <chrono>
#include <string>

namespace bodies::app {

class ProgressBar {
 public:
  ProgressBar(std::string label, int total);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void Update(int done);
  void Finish();

 private:
  void Draw(int done);
  std::string label_;
  int total_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace bodies::app
