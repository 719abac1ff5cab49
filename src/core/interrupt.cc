#include "core/interrupt.h"

#include <csignal>
#include <cstdio>
#include <cstdlib>

namespace bodies {
namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void OnInterrupt(int signal_number) {
  if (g_signal != 0) {
    // The second request: the default action (the process ends now).
    std::signal(signal_number, SIG_DFL);
    std::raise(signal_number);
    return;
  }
  g_signal = signal_number;
}

// BODIES_TEST_SIGTERM_AFTER_FRAMES, read once (-1 when unset or not a positive number).
int TestInterruptFrames() {
  static const int frames = [] {
    const char* text = std::getenv("BODIES_TEST_SIGTERM_AFTER_FRAMES");
    if (text == nullptr) return -1;
    char* end = nullptr;
    const long value = std::strtol(text, &end, 10);
    return end != text && *end == '\0' && value > 0 ? static_cast<int>(value) : -1;
  }();
  return frames;
}

}  // namespace

void InstallInterruptHandlers() {
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a blocking read returns and the loop sees the flag
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  std::signal(SIGXFSZ, SIG_IGN);
}

bool InterruptRequested() { return g_signal != 0; }

int InterruptSignal() { return static_cast<int>(g_signal); }

const char* InterruptSignalName() {
  switch (g_signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "a signal";
  }
}

void RaiseTestInterrupt(int frames_done) {
  const int after = TestInterruptFrames();
  if (after > 0 && frames_done == after) std::raise(SIGTERM);
}

}  // namespace bodies
