#include "testing/shared_data.h"

#include <cstdlib>
#include <filesystem>

#ifndef BODIES_DEFAULT_SHARED_DIR
#define BODIES_DEFAULT_SHARED_DIR "../shared"
#endif

namespace bodies::testing {

std::string SharedDir() {
  const char* env = std::getenv("BODIES_SHARED_DIR");
  return env != nullptr && env[0] != '\0' ? std::string(env)
                                          : std::string(BODIES_DEFAULT_SHARED_DIR);
}

std::string SharedPath(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(SharedDir()) / relative;
  std::error_code ec;
  return std::filesystem::exists(p, ec) ? p.string() : std::string();
}

bool SharedDataRequired() {
  const char* env = std::getenv("BODIES_REQUIRE_SHARED_DATA");
  return env != nullptr && std::string(env) == "1";
}

}  // namespace bodies::testing
