#include "io/ply.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/text_scan.h"

namespace bodies {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the PLY reader and writer take the host's bytes as binary_little_endian");

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;  // of a list
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

int TypeBytes(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 4;
}

bool ParseType(std::string_view name, PlyType& type) {
  // Both the original names and the sized ones of later writers (Turk 1994; rply, VCG, PCL).
  struct Entry {
    std::string_view a, b;
    PlyType type;
  };
  static constexpr Entry kTypes[] = {
      {"char", "int8", PlyType::kInt8},        {"uchar", "uint8", PlyType::kUint8},
      {"short", "int16", PlyType::kInt16},     {"ushort", "uint16", PlyType::kUint16},
      {"int", "int32", PlyType::kInt32},       {"uint", "uint32", PlyType::kUint32},
      {"float", "float32", PlyType::kFloat32}, {"double", "float64", PlyType::kFloat64}};
  for (const Entry& e : kTypes) {
    if (name == e.a || name == e.b) {
      type = e.type;
      return true;
    }
  }
  return false;
}

double LoadBinary(PlyType type, const char* p) {
  switch (type) {
    case PlyType::kInt8: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case PlyType::kUint8: {
      std::uint8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case PlyType::kInt16: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case PlyType::kUint16: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case PlyType::kInt32: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case PlyType::kUint32: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case PlyType::kFloat32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case PlyType::kFloat64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
  }
  return 0;
}

// Reads the items of every element, one value at a time, from ascii tokens or binary bytes.
class PlyData {
 public:
  PlyData(const std::string& path, const std::string& text, std::size_t offset, bool binary)
      : path_(path), text_(text), pos_(offset), binary_(binary) {}

  // The next value of `type`; `where` names it in an error.
  double Next(PlyType type, const std::string& where) {
    if (binary_) {
      const auto bytes = static_cast<std::size_t>(TypeBytes(type));
      if (text_.size() - pos_ < bytes) ThrowInputError(path_, "data ends inside " + where);
      const double value = LoadBinary(type, text_.data() + pos_);
      pos_ += bytes;
      return value;
    }
    while (pos_ < text_.size() && IsSpace(text_[pos_])) ++pos_;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !IsSpace(text_[pos_])) ++pos_;
    if (start == pos_) ThrowInputError(path_, "data ends inside " + where);
    double value = 0;
    const std::string_view token(text_.data() + start, pos_ - start);
    if (!ParseDouble(token, value))
      ThrowInputError(path_, "bad number '" + std::string(token.substr(0, 32)) + "' in " + where);
    return value;
  }

  std::size_t remaining() const { return text_.size() - pos_; }

 private:
  static bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  const std::string& path_;
  const std::string& text_;
  std::size_t pos_;
  bool binary_;
};

// The list count: a non-negative integer small enough for any real polygon.
constexpr double kMaxListCount = 1 << 20;

std::string Item(const PlyElement& element, std::size_t i) {
  return element.name + " " + std::to_string(i);
}

}  // namespace

PlyMesh ReadPly(const std::string& path) {
  const std::string text = ReadWholeFile(path);
  // --- header ---
  if (text.rfind("ply", 0) != 0 || text.size() < 4 || (text[3] != '\n' && text[3] != '\r'))
    ThrowInputError(path, "not a PLY file (no 'ply' first line)");
  std::vector<PlyElement> elements;
  std::string format;
  std::size_t pos = 0;
  std::size_t data_offset = std::string::npos;
  int line_number = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) break;
    std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    ++line_number;
    const std::string at = "header line " + std::to_string(line_number);
    std::string_view rest = line;
    const std::string_view keyword = NextToken(rest);
    if (line_number == 1 || keyword.empty() || keyword == "comment" || keyword == "obj_info")
      continue;
    if (keyword == "end_header") {
      data_offset = pos;
      break;
    }
    if (keyword == "format") {
      format = std::string(NextToken(rest));
      if (format != "ascii" && format != "binary_little_endian") {
        ThrowInputError(path, "format '" + format.substr(0, 32) +
                                  "' not supported (ascii or binary_little_endian)");
      }
    } else if (keyword == "element") {
      PlyElement element;
      element.name = std::string(NextToken(rest));
      double count = 0;
      if (element.name.empty() || !ParseDouble(NextToken(rest), count) || count < 0 ||
          count != std::floor(count) || count > 4e9) {
        ThrowInputError(path, at + ": expected 'element NAME COUNT'");
      }
      element.count = static_cast<std::size_t>(count);
      elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (elements.empty()) ThrowInputError(path, at + ": property before any element");
      PlyProperty property;
      std::string_view type = NextToken(rest);
      if (type == "list") {
        property.is_list = true;
        const std::string_view count_type = NextToken(rest);
        if (!ParseType(count_type, property.count_type) ||
            property.count_type == PlyType::kFloat32 || property.count_type == PlyType::kFloat64)
          ThrowInputError(path, at + ": bad list count type '" + std::string(count_type) + "'");
        type = NextToken(rest);
      }
      if (!ParseType(type, property.type))
        ThrowInputError(path, at + ": unknown property type '" + std::string(type) + "'");
      property.name = std::string(NextToken(rest));
      if (property.name.empty()) ThrowInputError(path, at + ": property without a name");
      elements.back().properties.push_back(std::move(property));
    } else {
      ThrowInputError(path, at + ": unknown keyword '" + std::string(keyword.substr(0, 32)) + "'");
    }
  }
  if (data_offset == std::string::npos) ThrowInputError(path, "no end_header line");
  if (format.empty()) ThrowInputError(path, "no format line");
  const bool binary = format == "binary_little_endian";

  // --- which properties matter ---
  const PlyElement* vertex = nullptr;
  int xyz[3] = {-1, -1, -1};
  int normal[3] = {-1, -1, -1};
  int face_list = -1;
  for (const PlyElement& element : elements) {
    if (element.name == "vertex") vertex = &element;
  }
  if (vertex == nullptr) ThrowInputError(path, "no vertex element");
  for (std::size_t p = 0; p < vertex->properties.size(); ++p) {
    const PlyProperty& property = vertex->properties[p];
    for (int k = 0; k < 3; ++k) {
      if (property.is_list) continue;
      if (property.name == std::string(1, static_cast<char>('x' + k))) xyz[k] = static_cast<int>(p);
      if (property.name == std::string("n") + static_cast<char>('x' + k))
        normal[k] = static_cast<int>(p);
    }
  }
  if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)
    ThrowInputError(path, "the vertex element lacks one of x, y, z");
  const bool has_normals = normal[0] >= 0 && normal[1] >= 0 && normal[2] >= 0;

  // Every item takes at least one byte per scalar (binary) or two (ascii: a digit and a space),
  // so counts beyond the file's size are refused before anything is allocated.
  const std::size_t available = text.size() - data_offset;
  for (const PlyElement& element : elements) {
    std::size_t min_bytes = 0;
    for (const PlyProperty& property : element.properties)
      min_bytes += property.is_list
                       ? static_cast<std::size_t>(TypeBytes(property.count_type))
                       : static_cast<std::size_t>(binary ? TypeBytes(property.type) : 2);
    min_bytes = std::max<std::size_t>(min_bytes, binary ? 1 : 2);
    if (element.count > (available + 1) / min_bytes) {
      ThrowInputError(path, "element " + element.name + " has " + std::to_string(element.count) +
                                " items, more than the file's " + std::to_string(available) +
                                " data bytes hold");
    }
  }

  // --- data ---
  PlyMesh mesh;
  PlyData data(path, text, data_offset, binary);
  std::vector<double> values;
  for (const PlyElement& element : elements) {
    const bool is_vertex = &element == vertex;
    const bool is_face = element.name == "face";
    if (is_face) {
      for (std::size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& property = element.properties[p];
        if (property.is_list &&
            (property.name == "vertex_indices" || property.name == "vertex_index")) {
          face_list = static_cast<int>(p);
        }
      }
    }
    if (is_vertex) {
      mesh.points.reserve(element.count);
      if (has_normals) mesh.normals.reserve(element.count);
    }
    values.resize(element.properties.size());
    std::vector<int> corners;
    for (std::size_t i = 0; i < element.count; ++i) {
      for (std::size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& property = element.properties[p];
        if (!property.is_list) {
          values[p] = data.Next(property.type, Item(element, i));
          continue;
        }
        const double count = data.Next(property.count_type, Item(element, i));
        if (count < 0 || count > kMaxListCount || count != std::floor(count))
          ThrowInputError(path, "bad list length in " + Item(element, i));
        const bool keep = is_face && static_cast<int>(p) == face_list;
        if (keep) corners.clear();
        for (int c = 0; c < static_cast<int>(count); ++c) {
          const double index = data.Next(property.type, Item(element, i));
          if (!keep) continue;
          if (index < 0 || index >= static_cast<double>(mesh.points.size()) ||
              index != std::floor(index)) {
            ThrowInputError(path, Item(element, i) + ": vertex index " +
                                      std::to_string(static_cast<long long>(index)) +
                                      " out of range (" + std::to_string(mesh.points.size()) +
                                      " vertices)");
          }
          corners.push_back(static_cast<int>(index));
        }
        if (keep) {
          if (corners.size() < 3)
            ThrowInputError(path, Item(element, i) + " has fewer than 3 corners");
          for (std::size_t c = 1; c + 1 < corners.size(); ++c)
            mesh.triangles.emplace_back(corners[0], corners[c], corners[c + 1]);
        }
      }
      if (is_vertex) {
        const Eigen::Vector3d point(values[xyz[0]], values[xyz[1]], values[xyz[2]]);
        if (!point.allFinite()) ThrowInputError(path, Item(element, i) + ": non-finite coordinate");
        mesh.points.push_back(point);
        if (has_normals)
          mesh.normals.emplace_back(values[normal[0]], values[normal[1]], values[normal[2]]);
      }
    }
  }
  if (mesh.points.empty()) ThrowInputError(path, "has no vertices");
  return mesh;
}

void WritePlyPoints(const std::string& path, const std::vector<Eigen::Vector3d>& points,
                    const std::vector<Eigen::Vector3d>& normals, const std::string& comment) {
  if (!normals.empty() && normals.size() != points.size())
    ThrowInputError(path, "the normals' count differs from the points'");
  std::string bytes = "ply\nformat binary_little_endian 1.0\n";
  if (!comment.empty()) bytes += "comment " + comment + "\n";
  bytes += "element vertex " + std::to_string(points.size()) +
           "\nproperty float x\nproperty float y\nproperty float z\n";
  if (!normals.empty()) bytes += "property float nx\nproperty float ny\nproperty float nz\n";
  bytes += "end_header\n";
  const std::size_t per_point = normals.empty() ? 3 : 6;
  std::vector<float> record(per_point);
  bytes.reserve(bytes.size() + points.size() * per_point * sizeof(float));
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int k = 0; k < 3; ++k) record[k] = static_cast<float>(points[i][k]);
    if (!normals.empty())
      for (int k = 0; k < 3; ++k) record[3 + k] = static_cast<float>(normals[i][k]);
    bytes.append(reinterpret_cast<const char*>(record.data()), per_point * sizeof(float));
  }
  WriteFileAtomically(path, bytes);
}

}  // namespace bodies
