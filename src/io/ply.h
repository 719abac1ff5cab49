#pragma once

// Stanford PLY files (Turk 1994; the format of most 3D scanners' and photogrammetry tools'
// exports), read without a library: the header (`format`, `element NAME COUNT`, `property TYPE
// NAME`, `property list COUNT_TYPE INDEX_TYPE NAME`, `comment`, `obj_info`, `end_header`), then
// the elements in header order, ascii or binary_little_endian. Kept: the `vertex` element's x y z
// (and nx ny nz when all three are there), and the `face` element's `vertex_indices` (or
// `vertex_index`) lists, fan-triangulated. Other elements and properties are parsed and skipped.
// Coordinates are returned in the file's units (scans: metres).

#include <string>
#include <vector>

#include <Eigen/Core>

namespace bodies {

struct PlyMesh {
  std::vector<Eigen::Vector3d> points;     // one per vertex
  std::vector<Eigen::Vector3d> normals;    // empty, or one per vertex (as stored, not normalized)
  std::vector<Eigen::Vector3i> triangles;  // faces with k corners give k - 2 triangles (a fan)

  int num_vertices() const { return static_cast<int>(points.size()); }
};

// InputError "PATH: problem" (naming the element and item where it is in the data) for a missing
// file, a header that is not PLY or lacks vertex x y z, binary_big_endian, an unknown type, data
// that is short or malformed, a non-finite coordinate, a face with fewer than 3 corners or an
// index out of range. The counts are checked against the file's size before anything is
// allocated, so a short header cannot ask for gigabytes.
PlyMesh ReadPly(const std::string& path);

// Writes `points` (and `normals` when not empty, one per point) as a binary_little_endian PLY
// with float x y z [nx ny nz] and no faces, atomically (core/atomic_file.h). InputError naming
// `path` when it cannot be written or the normals' count differs.
void WritePlyPoints(const std::string& path, const std::vector<Eigen::Vector3d>& points,
                    const std::vector<Eigen::Vector3d>& normals = {},
                    const std::string& comment = "");

}  // namespace bodies
