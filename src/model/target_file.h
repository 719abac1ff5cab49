#pragma once

// MakeHuman `.target` files: sparse per-vertex displacements ("morph targets").
// Format (../shared/makehuman/README.md): `#` comment lines, then lines
// `<vertexIndex> <dx> <dy> <dz>` with a 0-based index into the base mesh and deltas in the
// mesh's units (MakeHuman: decimetres). A shaped mesh is V = V_base + sum_t w_t * delta_t.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace bodies {

struct Target {
  std::vector<int> indices;             // vertex indices, as listed in the file
  std::vector<Eigen::Vector3d> deltas;  // displacement of each listed vertex, file units

  int size() const { return static_cast<int>(indices.size()); }
  // positions (3N) += weight * scale * delta.
  void AddTo(double weight, double scale, Eigen::VectorXd& positions) const;
};

// Reads `path`. Throws InputError "PATH:LINE: problem" for a missing file, a line without exactly
// an index and three finite numbers, or an index outside [0, num_vertices).
Target ReadTargetFile(const std::string& path, int num_vertices);

}  // namespace bodies
