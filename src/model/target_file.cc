#include "model/target_file.h"

#include <charconv>
#include <cmath>
#include <string_view>

#include "core/error.h"
#include "core/text_scan.h"

namespace bodies {

void Target::AddTo(double weight, double scale, Eigen::VectorXd& positions) const {
  const double factor = weight * scale;
  if (factor == 0) return;
  for (int k = 0; k < size(); ++k) positions.segment<3>(3 * indices[k]) += factor * deltas[k];
}

Target ReadTargetFile(const std::string& path, int num_vertices) {
  const std::string text = ReadWholeFile(path);
  Target target;
  long line_number = 0;
  std::size_t line_begin = 0;
  while (line_begin < text.size()) {
    std::size_t line_end = text.find('\n', line_begin);
    if (line_end == std::string::npos) line_end = text.size();
    std::string_view rest(text.data() + line_begin, line_end - line_begin);
    line_begin = line_end + 1;
    ++line_number;
    const std::string_view first = NextToken(rest);
    if (first.empty() || first[0] == '#') continue;
    int index = 0;
    const auto [ptr, ec] = std::from_chars(first.data(), first.data() + first.size(), index);
    if (ec != std::errc() || ptr != first.data() + first.size()) {
      ThrowInputError(path, "expected '<vertexIndex> <dx> <dy> <dz>'", line_number);
    }
    if (index < 0 || index >= num_vertices) {
      ThrowInputError(path,
                      "vertex index " + std::to_string(index) + " outside [0, " +
                          std::to_string(num_vertices) + ")",
                      line_number);
    }
    Eigen::Vector3d delta;
    for (int k = 0; k < 3; ++k) {
      if (!ParseDouble(NextToken(rest), delta[k])) {
        ThrowInputError(path, "expected 3 finite deltas after the vertex index", line_number);
      }
    }
    if (!NextToken(rest).empty()) {
      ThrowInputError(path, "unexpected text after the 3 deltas", line_number);
    }
    target.indices.push_back(index);
    target.deltas.push_back(delta);
  }
  return target;
}

}  // namespace bodies
