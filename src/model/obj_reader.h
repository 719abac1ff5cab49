#pragma once

// A minimal Wavefront OBJ reader for triangle/quad meshes with face groups (MakeHuman's
// base.obj). Positions are returned in the file's units; callers convert (MakeHuman: dm -> m).
// Reads the whole file once and parses numbers with std::from_chars: base.obj (1.7 MB) parses
// in a few milliseconds.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace bodies {

struct ObjMesh {
  Eigen::VectorXd positions;               // 3N, x0 y0 z0 x1 ..., file units
  std::vector<Eigen::Vector2f> texcoords;  // `vt` records, in file order
  std::vector<std::string> group_names;    // `g` names, in order of first appearance
  // Faces in CSR form: corners of face f are [face_offset[f], face_offset[f + 1]).
  std::vector<int> face_offset = {0};
  std::vector<int> corner_vertex;    // 0-based vertex index
  std::vector<int> corner_texcoord;  // 0-based `vt` index, -1 when the face has none
  std::vector<int> face_group;       // index into group_names, -1 before any `g`

  int num_vertices() const { return static_cast<int>(positions.size() / 3); }
  int num_faces() const { return static_cast<int>(face_group.size()); }
  int FindGroup(const std::string& name) const;  // -1 when absent
  // Distinct vertices used by the faces of group `group`, ascending.
  std::vector<int> GroupVertices(int group) const;
};

// Reads `path`; throws InputError "PATH:LINE: problem" for a missing file, a malformed record, a
// face index out of range or a non-finite coordinate. Supports `v`, `vt`, `g`, `f` (v, v/vt,
// v//vn, v/vt/vn corners, negative indices); other records (`vn`, `s`, `o`, `usemtl`, ...) are
// ignored.
ObjMesh ReadObj(const std::string& path);

}  // namespace bodies
