#pragma once

// Reading JSON files at the input boundary, with the one-line error format of core/error.h.

#include <nlohmann/json.hpp>
#include <string>

#include "core/error.h"

namespace bodies {

// Deepest nesting a bodies JSON file may have; every format nests a few levels. nlohmann parses
// iteratively but copies and dumps recursively, one stack frame per level, so a file of ~100,000
// nested brackets (200 KB) would overflow the stack where it is copied or quoted in a message.
inline constexpr int kMaxJsonDepth = 64;

// The parser callback for nlohmann's parse(input, callback) that rejects nesting deeper than
// kMaxJsonDepth with InputError "PATH: JSON nested deeper than 64 levels".
template <class Json = nlohmann::json>
typename Json::parser_callback_t JsonDepthLimit(const std::string& path) {
  return [path](int depth, typename Json::parse_event_t, Json&) {
    if (depth > kMaxJsonDepth) {
      ThrowInputError(path, "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    }
    return true;
  };
}

// Parses the file at `path`. InputError "PATH: cannot open WHAT" when it cannot be read,
// "PATH: bad JSON: ..." when it does not parse, and JsonDepthLimit's past kMaxJsonDepth. `what`
// names the kind of file ("landmarks file").
nlohmann::json ReadJsonFile(const std::string& path, const std::string& what);

}  // namespace bodies
