#pragma once
// The message of the InputError a call throws, for tests of bad input.

#include <string>

#include "core/error.h"

namespace bodies::testing {

// The message of the InputError that `read` throws ("" when it throws none).
template <typename Read>
std::string ErrorOf(Read read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace bodies::testing
