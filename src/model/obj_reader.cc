#include "model/obj_reader.h"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "core/error.h"
#include "core/text_scan.h"

namespace bodies {
namespace {

// OBJ indices are 1-based; negative ones count back from the last record read so far.
bool ResolveIndex(int raw, int count, int& index) {
  index = raw > 0 ? raw - 1 : count + raw;
  return raw != 0 && index >= 0 && index < count;
}

}  // namespace

int ObjMesh::FindGroup(const std::string& name) const {
  const auto it = std::find(group_names.begin(), group_names.end(), name);
  return it == group_names.end() ? -1 : static_cast<int>(it - group_names.begin());
}

std::vector<int> ObjMesh::GroupVertices(int group) const {
  std::vector<int> out;
  for (int f = 0; f < num_faces(); ++f) {
    if (face_group[f] != group) continue;
    out.insert(out.end(), corner_vertex.begin() + face_offset[f],
               corner_vertex.begin() + face_offset[f + 1]);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

ObjMesh ReadObj(const std::string& path) {
  const std::string text = ReadWholeFile(path);
  ObjMesh mesh;
  std::vector<double> positions;
  int current_group = -1;
  long line_number = 0;
  std::size_t line_begin = 0;
  while (line_begin < text.size()) {
    std::size_t line_end = text.find('\n', line_begin);
    if (line_end == std::string::npos) line_end = text.size();
    std::string_view rest(text.data() + line_begin, line_end - line_begin);
    line_begin = line_end + 1;
    ++line_number;
    const std::string_view keyword = NextToken(rest);
    if (keyword.empty() || keyword[0] == '#') continue;
    if (keyword == "v") {
      for (int k = 0; k < 3; ++k) {
        double value = 0;
        if (!ParseDouble(NextToken(rest), value)) {
          ThrowInputError(path, "vertex needs 3 finite coordinates", line_number);
        }
        positions.push_back(value);
      }
    } else if (keyword == "vt") {
      double u = 0;
      double v = 0;
      if (!ParseDouble(NextToken(rest), u) || !ParseDouble(NextToken(rest), v)) {
        ThrowInputError(path, "texture coordinate needs 2 finite numbers", line_number);
      }
      mesh.texcoords.emplace_back(static_cast<float>(u), static_cast<float>(v));
    } else if (keyword == "g") {
      const std::string name(NextToken(rest));
      current_group = mesh.FindGroup(name);
      if (current_group < 0) {
        current_group = static_cast<int>(mesh.group_names.size());
        mesh.group_names.push_back(name);
      }
    } else if (keyword == "f") {
      const int vertex_count = static_cast<int>(positions.size() / 3);
      const int texcoord_count = static_cast<int>(mesh.texcoords.size());
      int corners = 0;
      for (std::string_view corner = NextToken(rest); !corner.empty(); corner = NextToken(rest)) {
        const std::size_t slash = corner.find('/');
        int raw = 0;
        int vertex = 0;
        if (!ParseInt(corner.substr(0, slash), raw) || !ResolveIndex(raw, vertex_count, vertex)) {
          ThrowInputError(path, "face vertex index missing or out of range", line_number);
        }
        int texcoord = -1;
        if (slash != std::string_view::npos) {
          std::string_view tail = corner.substr(slash + 1);
          tail = tail.substr(0, tail.find('/'));
          if (!tail.empty() &&
              (!ParseInt(tail, raw) || !ResolveIndex(raw, texcoord_count, texcoord))) {
            ThrowInputError(path, "face texture index out of range", line_number);
          }
        }
        mesh.corner_vertex.push_back(vertex);
        mesh.corner_texcoord.push_back(texcoord);
        ++corners;
      }
      if (corners < 3) ThrowInputError(path, "face needs at least 3 corners", line_number);
      mesh.face_offset.push_back(static_cast<int>(mesh.corner_vertex.size()));
      mesh.face_group.push_back(current_group);
    }
  }
  mesh.positions = Eigen::Map<const Eigen::VectorXd>(positions.data(),
                                                     static_cast<Eigen::Index>(positions.size()));
  return mesh;
}

}  // namespace bodies
