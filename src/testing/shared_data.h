#pragma once

// Access to ../shared/ (MakeHuman assets, mocap clips, real depth frames) from tests. That data
// comes from outside the project and is never committed; tests that need it skip with a message
// naming the missing folder, and CI always has it.

#include <string>

namespace bodies::testing {

// BODIES_SHARED_DIR from the environment (set by CTest), else the path configured at build time.
std::string SharedDir();

// SharedDir()/relative if it exists, else an empty string.
std::string SharedPath(const std::string& relative);

// Whether the environment sets BODIES_REQUIRE_SHARED_DATA=1 (.ci/run does): then a test whose
// shared data is missing fails instead of skipping, so that CI cannot pass by skipping.
bool SharedDataRequired();

}  // namespace bodies::testing

// Skips the current test (with the reason) when ../shared/RELATIVE is missing, or fails it under
// BODIES_REQUIRE_SHARED_DATA=1; otherwise declares `const std::string VAR` holding its path.
#define BODIES_REQUIRE_SHARED(VAR, RELATIVE)                                                 \
  const std::string VAR = ::bodies::testing::SharedPath(RELATIVE);                           \
  if (VAR.empty()) {                                                                         \
    if (::bodies::testing::SharedDataRequired()) {                                           \
      FAIL() << "needs " << ::bodies::testing::SharedDir() << "/" << (RELATIVE)              \
             << " (shared data from outside the project), and BODIES_REQUIRE_SHARED_DATA=1"; \
    }                                                                                        \
    GTEST_SKIP() << "needs " << ::bodies::testing::SharedDir() << "/" << (RELATIVE)          \
                 << " (shared data from outside the project; CI has it)";                    \
  }
