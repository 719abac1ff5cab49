#include "apps/bodies/progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <utility>

namespace bodies::app {
namespace {
constexpr int kBarWidth = 30;
constexpr double kMinRedrawSeconds = 0.1;
bool quiet = false;
}  // namespace

void SetQuiet(bool value) { quiet = value; }
bool Quiet() { return quiet; }

ProgressBar::ProgressBar(std::string label, int total, std::string unit)
    : label_(std::move(label)),
      total_(std::max(total, 1)),
      unit_(std::move(unit)),
      enabled_(!quiet && ::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() {
  if (enabled_ && !finished_) std::fputc('\n', stderr);
}

void ProgressBar::Update(int done) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && std::chrono::duration<double>(now - last_draw_).count() < kMinRedrawSeconds)
    return;
  last_draw_ = now;
  Draw(done);
}

void ProgressBar::Update(int done, int total) {
  total_ = std::max(total, 1);
  Update(done);
}

void ProgressBar::Finish() {
  if (!enabled_ || finished_) return;
  Draw(total_);
  std::fputc('\n', stderr);
  finished_ = true;
}

void ProgressBar::Draw(int done) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const int filled = kBarWidth * std::clamp(done, 0, total_) / total_;
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(kBarWidth - filled), '.');
  const double eta = rate > 0 ? (total_ - done) / rate : 0.0;
  std::fprintf(stderr, "\r%s [%s] %d/%d  %.1f %s/s  ETA %.0f s   ", label_.c_str(), bar.c_str(),
               done, total_, rate, unit_.c_str(), eta);
  std::fflush(stderr);
}

}  // namespace bodies::app
