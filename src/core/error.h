#pragma once

// The three error channels of the project (STYLE.md, habit 8):
//  - programmer errors: assert / BODIES_CHECK (aborts: a bug, never user input);
//  - bad input at an I/O or API boundary: throw InputError (the CLI exits 2, one line on stderr);
//  - an output that cannot be written (disk full, a file size limit): throw OutputError (the CLI
//    exits 1, one line on stderr; the atomic writers leave no partial file);
//  - numerical outcomes: termination enums in the solvers' Summary types, never exceptions.

#include <stdexcept>
#include <string>

namespace bodies {

// Bad input: a missing, unreadable or malformed file, a wrong size, an invalid option value.
// The message names the file (and line where it applies) and the problem, on one line.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// "FILE:LINE: problem" or "FILE: problem" (line <= 0), the single format for input errors.
[[noreturn]] void ThrowInputError(const std::string& file, const std::string& problem,
                                  long line = 0);

// A write that failed on a good request: no space left, a file size limit, an I/O error. The
// message names the file and the system's reason, on one line.
class OutputError : public std::runtime_error {
 public:
  explicit OutputError(const std::string& message) : std::runtime_error(message) {}
};

// "FILE: problem".
[[noreturn]] void ThrowOutputError(const std::string& file, const std::string& problem);

[[noreturn]] void CheckFailed(const char* expr, const char* file, int line, const std::string& msg);

}  // namespace bodies

// Invariant that only a bug can break; active in every build type.
#define BODIES_CHECK(cond, msg)                                           \
  do {                                                                    \
    if (!(cond)) ::bodies::CheckFailed(#cond, __FILE__, __LINE__, (msg)); \
  } while (false)
