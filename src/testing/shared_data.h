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

}  // namespace bodies::testing

// Skips the current test (with the reason) when ../shared/RELATIVE is missing; otherwise declares
// `const std::string VAR` holding its path.
#define BODIES_REQUIRE_SHARED(VAR, RELATIVE)                                        \
  const std::string VAR = ::bodies::testing::SharedPath(RELATIVE);                  \
  if (VAR.empty()) {                                                                \
    GTEST_SKIP() << "needs " << ::bodies::testing::SharedDir() << "/" << (RELATIVE) \
                 << " (shared data from outside the project; CI has it)";           \
  }
