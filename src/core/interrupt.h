#pragma once

// Ctrl-C (SIGINT) and SIGTERM as a request to stop, not a crash: the first one only sets a flag
// that the long loops (a fit's frames, a simulation's frames) poll, so that they stop after the
// frame at hand and write a complete output of the frames done, marked interrupted. A second
// signal ends the process at once (its default action): the staged output folder it leaves is
// a hidden sibling (core/atomic_file.h), never a half-written result.

namespace bodies {

// Installs the handlers of SIGINT and SIGTERM (the handler stores the signal in a
// sig_atomic_t and does nothing else), and ignores SIGXFSZ so that a write past a file size
// limit (ulimit -f) fails with EFBIG and is reported, instead of killing the process.
void InstallInterruptHandlers();

// Whether SIGINT or SIGTERM arrived since InstallInterruptHandlers.
bool InterruptRequested();
// The signal that requested the stop (SIGINT or SIGTERM), 0 when none.
int InterruptSignal();
// "SIGINT", "SIGTERM" (or "signal N").
const char* InterruptSignalName();

// Test support, inert unless the environment sets BODIES_TEST_SIGTERM_AFTER_FRAMES=N: raises
// SIGTERM (through the installed handler, as `kill` would) once `frames_done` reaches N, so that
// a test interrupts a child process after a known number of frames instead of racing a timer.
void RaiseTestInterrupt(int frames_done);

}  // namespace bodies
