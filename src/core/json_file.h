#pragma once

// Reading JSON files at the input boundary, with the one-line error format of core/error.h.

#include <nlohmann/json.hpp>
#include <string>

namespace bodies {

// Parses the file at `path`. InputError "PATH: cannot open WHAT" when it cannot be read, and
// "PATH: bad JSON: ..." when it does not parse. `what` names the kind of file ("landmarks file").
nlohmann::json ReadJsonFile(const std::string& path, const std::string& what);

}  // namespace bodies
