#include "core/json_file.h"

#include <fstream>

#include "core/error.h"

namespace bodies {

nlohmann::json ReadJsonFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, "cannot open " + what);
  try {
    return nlohmann::json::parse(in, JsonDepthLimit(path));
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
    ThrowInputError(path, std::string("bad JSON: ") + e.what());
  }
}

}  // namespace bodies
