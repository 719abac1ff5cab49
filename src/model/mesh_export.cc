#include "model/mesh_export.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <utility>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "model/gltf_export.h"

namespace bodies {
namespace {

static_assert(std::endian::native == std::endian::little,
              "WritePly writes the host's float and int bytes as binary_little_endian");

// Significant digits of coordinates in text formats: 9 keeps metres to a nanometre for a body
// and round-trips every float exactly.
constexpr int kTextDigits = 9;
// Twice the area below which a triangle adds nothing to its vertices' normals (m^2).
constexpr double kDegenerateDoubleArea = 1e-20;

void AppendNumber(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value,
                                    std::chars_format::general, kTextDigits);
  out.append(buffer, result.ptr);
}

void AppendIndex(std::string& out, long value) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

void CheckVertices(const std::string& path, const BodyModel& model,
                   const Eigen::VectorXd& vertices) {
  if (vertices.size() != 3 * static_cast<Eigen::Index>(model.num_vertices())) {
    ThrowInputError(path, "vertex array has " + std::to_string(vertices.size()) +
                              " coordinates, the model needs " +
                              std::to_string(3 * model.num_vertices()));
  }
  if (!vertices.allFinite())
    ThrowInputError(path, "vertex coordinates are not finite (NaN or inf)");
}

std::string Lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

Eigen::VectorXd AreaWeightedVertexNormals(const BodyModel& model, const Eigen::VectorXd& vertices) {
  const int nv = model.num_vertices();
  BODIES_CHECK(vertices.size() == 3 * nv, "vertex array size");
  Eigen::VectorXd normals = Eigen::VectorXd::Zero(3 * nv);
  for (const Eigen::Vector3i& t : model.triangles) {
    const Eigen::Vector3d a = vertices.segment<3>(3 * t[0]);
    const Eigen::Vector3d b = vertices.segment<3>(3 * t[1]);
    const Eigen::Vector3d c = vertices.segment<3>(3 * t[2]);
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (!(n.norm() > kDegenerateDoubleArea)) continue;
    for (int k = 0; k < 3; ++k) normals.segment<3>(3 * t[k]) += n;
  }
  for (int i = 0; i < nv; ++i) {
    auto n = normals.segment<3>(3 * i);
    const double length = n.norm();
    if (length > kDegenerateDoubleArea) {
      n /= length;
    } else {
      n = Eigen::Vector3d::UnitY();
    }
  }
  return normals;
}

void WriteObj(const std::string& path, const BodyModel& model, const Eigen::VectorXd& vertices,
              const ObjOptions& options) {
  CheckVertices(path, model, vertices);
  const int nv = model.num_vertices();
  const bool uvs = options.write_uvs && !model.corner_uvs.empty();
  const bool material = !options.texture_image.empty();

  // Corner UVs repeat across the triangles around a vertex: write each distinct pair once.
  std::vector<int> corner_uv_index;
  std::vector<Eigen::Vector2f> distinct_uvs;
  if (uvs) {
    std::map<std::pair<float, float>, int> index_of;
    corner_uv_index.reserve(model.corner_uvs.size());
    for (const Eigen::Vector2f& uv : model.corner_uvs) {
      const auto [it, added] =
          index_of.emplace(std::make_pair(uv.x(), uv.y()), static_cast<int>(distinct_uvs.size()));
      if (added) distinct_uvs.push_back(uv);
      corner_uv_index.push_back(it->second);
    }
  }

  std::string text;
  text += "# bodies mesh: " + model.name + ", metres, model frame (Y up, facing +Z)\n";
  const std::filesystem::path obj_path(path);
  std::filesystem::path mtl_path = obj_path;
  mtl_path.replace_extension(".mtl");
  if (material) {
    text += "mtllib " + mtl_path.filename().string() + "\n";
  }
  for (int i = 0; i < nv; ++i) {
    text += "v ";
    for (int k = 0; k < 3; ++k) {
      if (k > 0) text += ' ';
      AppendNumber(text, vertices[3 * i + k]);
    }
    text += '\n';
  }
  for (const Eigen::Vector2f& uv : distinct_uvs) {
    text += "vt ";
    AppendNumber(text, uv.x());
    text += ' ';
    AppendNumber(text, uv.y());
    text += '\n';
  }
  if (options.write_normals) {
    const Eigen::VectorXd normals = AreaWeightedVertexNormals(model, vertices);
    for (int i = 0; i < nv; ++i) {
      text += "vn ";
      for (int k = 0; k < 3; ++k) {
        if (k > 0) text += ' ';
        AppendNumber(text, normals[3 * i + k]);
      }
      text += '\n';
    }
  }
  if (material) text += "usemtl " + options.material_name + "\n";
  for (int t = 0; t < model.num_triangles(); ++t) {
    text += 'f';
    for (int k = 0; k < 3; ++k) {
      // OBJ indices are 1-based; a corner is v, v/vt, v//vn or v/vt/vn.
      const long v = model.triangles[t][k] + 1;
      text += ' ';
      AppendIndex(text, v);
      if (uvs || options.write_normals) {
        text += '/';
        if (uvs) AppendIndex(text, corner_uv_index[3 * t + k] + 1);
        if (options.write_normals) {
          text += '/';
          AppendIndex(text, v);
        }
      }
    }
    text += '\n';
  }

  if (material) {
    // White diffuse times the texture, no specular: the texture holds the observed colour.
    const std::string mtl = "newmtl " + options.material_name +
                            "\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nd 1\nillum 1\nmap_Kd " +
                            options.texture_image + "\n";
    WriteFileAtomically(mtl_path.string(), mtl);
    try {
      WriteFileAtomically(path, text);
    } catch (...) {
      // Leave no material behind for an OBJ that was not written.
      std::error_code ec;
      std::filesystem::remove(mtl_path, ec);
      throw;
    }
  } else {
    WriteFileAtomically(path, text);
  }
}

void WritePly(const std::string& path, const BodyModel& model, const Eigen::VectorXd& vertices) {
  CheckVertices(path, model, vertices);
  const int nv = model.num_vertices();
  const int nt = model.num_triangles();
  std::string bytes = "ply\nformat binary_little_endian 1.0\ncomment bodies mesh: " + model.name +
                      ", metres, model frame (Y up, facing +Z)\nelement vertex " +
                      std::to_string(nv) +
                      "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                      std::to_string(nt) + "\nproperty list uchar int vertex_indices\nend_header\n";
  const std::size_t header = bytes.size();
  constexpr std::size_t kFaceBytes = 1 + 3 * sizeof(std::int32_t);
  bytes.resize(header + 3 * sizeof(float) * nv + kFaceBytes * nt);
  char* out = bytes.data() + header;
  for (int i = 0; i < 3 * nv; ++i) {
    const float value = static_cast<float>(vertices[i]);
    std::memcpy(out, &value, sizeof(value));
    out += sizeof(value);
  }
  for (const Eigen::Vector3i& t : model.triangles) {
    *out++ = 3;
    for (int k = 0; k < 3; ++k) {
      const std::int32_t index = t[k];
      std::memcpy(out, &index, sizeof(index));
      out += sizeof(index);
    }
  }
  WriteFileAtomically(path, bytes);
}

void WriteMesh(const std::string& path, const BodyModel& model, const Eigen::VectorXd& shape) {
  const std::string extension = Lowercase(std::filesystem::path(path).extension().string());
  if (extension == ".glb") {
    WriteGlb(path, model, shape);
    return;
  }
  if (extension != ".obj" && extension != ".ply") {
    ThrowInputError(path, "unknown mesh format '" + extension + "' (expected .obj, .ply or .glb)");
  }
  if (shape.size() != 0 && shape.size() != model.num_shapes()) {
    ThrowInputError(path, "shape has " + std::to_string(shape.size()) + " weights, the model has " +
                              std::to_string(model.num_shapes()));
  }
  if (!shape.allFinite()) ThrowInputError(path, "shape weights are not finite (NaN or inf)");
  const Eigen::VectorXd vertices = model.RestVertices(shape);
  if (extension == ".obj") {
    WriteObj(path, model, vertices);
  } else {
    WritePly(path, model, vertices);
  }
}

}  // namespace bodies
