#pragma once

// Meshing of an implicit surface for the embedded default model: marching tetrahedra on a
// regular grid, then edge-collapse simplification and tangential relaxation on the surface.
//
// Why marching tetrahedra: unlike marching cubes it has no ambiguous cases, so the extracted
// surface of a field without zeros on grid points is always a closed, consistently oriented
// 2-manifold. Its triangles are uneven (slivers where the surface passes near a grid point) and
// about twice as many as needed, which the collapse pass removes: collapses obey the link
// condition (which keeps the mesh a manifold of the same topology) and reject normal flips.

#include <Eigen/Core>
#include <functional>
#include <vector>

namespace bodies::default_model {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside
};

using ScalarField = std::function<double(const Eigen::Vector3d&)>;
// Moves a point onto the surface (for example Newton steps along the field gradient).
using SurfaceProjector = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;

// Zero set of `field` (negative inside) over the box, sampled every `spacing_m`. `lipschitz`
// bounds |grad field|: along a grid row, points that the last value proves to be farther than two
// cell diagonals from the surface are not evaluated (only their sign matters there). The field is
// evaluated in parallel; the output order is deterministic.
TriangleMesh ExtractIsoSurface(const ScalarField& field, const Eigen::Vector3d& box_min,
                               const Eigen::Vector3d& box_max, double spacing_m, double lipschitz);

struct SimplifyOptions {
  int target_vertices = 11000;
  // A collapse is refused if a surrounding triangle's normal turns by more than this.
  double max_normal_turn_radians = 0.6;
  // ... or if it creates an edge longer than this many times the target edge length (the edge of
  // an equilateral triangle with the mean area at the target count).
  double max_edge_factor = 1.8;
};

// Collapses the shortest edges first (independent sets per pass) until the mesh has at most
// options.target_vertices vertices or no edge can collapse; merged vertices are projected.
void Simplify(TriangleMesh& mesh, const SurfaceProjector& project, const SimplifyOptions& options);

// Tangential Laplacian relaxation: each vertex moves `step` of the way to its neighbours'
// centroid within its tangent plane (normal from the adjacent triangles), then back onto the
// surface.
void Relax(TriangleMesh& mesh, const SurfaceProjector& project, int iterations, double step);

}  // namespace bodies::default_model
