#pragma once

// A one-line progress bar on stderr ("simulate [#####.....] 120/300  41.2 frames/s  ETA 4 s"),
// redrawn at most 10 times a second, only when stderr is a terminal (logs and tests stay clean)
// and the program is not quiet.

#include <chrono>
#include <string>

namespace bodies::app {

// `bodies --quiet`: no progress and no informational lines on stderr (warnings and errors still).
// Set once by main() while the options are parsed, before any command runs.
void SetQuiet(bool quiet);
bool Quiet();

class ProgressBar {
 public:
  // unit: what is counted, for the rate ("frames/s").
  ProgressBar(std::string label, int total, std::string unit = "frames");
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void Update(int done);
  void Update(int done, int total);  // a total known only once the work has started
  void Finish();

 private:
  void Draw(int done);
  std::string label_;
  int total_;
  std::string unit_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace bodies::app
