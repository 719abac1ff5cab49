#include "core/error.h"

#include <cstdio>
#include <cstdlib>

namespace bodies {

void ThrowInputError(const std::string& file, const std::string& problem, long line) {
  std::string message;
  message.reserve(file.size() + problem.size() + 24);
  message.append(file);
  if (line > 0) message.append(":").append(std::to_string(line));
  message.append(": ").append(problem);
  throw InputError(message);
}

void ThrowOutputError(const std::string& file, const std::string& problem) {
  throw OutputError(file + ": " + problem);
}

void CheckFailed(const char* expr, const char* file, int line, const std::string& msg) {
  std::fprintf(stderr, "bodies: internal error: %s:%d: check '%s' failed: %s\n", file, line, expr,
               msg.c_str());
  std::abort();
}

}  // namespace bodies
