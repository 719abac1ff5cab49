#pragma once

// Plane / triangle-mesh cross-sections as closed contours (DESIGN.md "Measurements").
//
// Robustness: a vertex exactly on the plane counts as above it (d >= 0), which is the section of
// the plane moved down by an infinitesimal amount. So every triangle crosses the plane in zero or
// two edges, a plane through vertices gives the same topology as a nearby plane, and every
// crossing point belongs to one mesh edge. Segments are linked through shared edges, so the
// linking is exact (no distance tolerance). A manifold mesh gives closed contours only; at a hole
// or a mesh boundary (an edge with one triangle) the chain stops and the contour is reported
// open (`closed = false`), and polygon operations close it with the chord between its ends. At a
// non-manifold edge (three or more triangles) the third and later segments end their chains there.
// Loops shorter than `min_contour_perimeter_m` (a plane through a single vertex makes a loop of
// zero length) are dropped.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace bodies {

// A plane with an orthonormal in-plane frame: model point x maps to
// ((x - origin) . u, (x - origin) . v), and its signed distance is (x - origin) . normal.
struct SlicePlane {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d v = Eigen::Vector3d::UnitZ();

  // The plane y = height with u = +X and v = +Z, so in-plane coordinates are (x, z) of the model.
  static SlicePlane Horizontal(double height);
  // Through `origin` with the given normal (need not be unit, must be non-zero); u is the unit
  // projection of the model axis least aligned with the normal, v = normal x u.
  static SlicePlane Through(const Eigen::Vector3d& origin, const Eigen::Vector3d& normal);

  Eigen::Vector2d ToPlane(const Eigen::Vector3d& point_in_model) const;
  Eigen::Vector3d ToModel(const Eigen::Vector2d& point_in_plane) const;
};

// The contours of one cross-section, stored back to back in one point array so that slicing in a
// loop reuses its buffers.
struct CrossSection {
  struct Contour {
    int begin = 0;  // range [begin, end) of `points`
    int end = 0;
    bool closed = true;
  };
  SlicePlane plane;
  std::vector<Eigen::Vector2d> points;  // in-plane coordinates, metres
  std::vector<Contour> contours;

  int size() const { return static_cast<int>(contours.size()); }
  std::span<const Eigen::Vector2d> Points(int contour) const;
  // The contour that encloses `point_in_plane`, the one of largest area when several nested ones
  // do (the outer surface is the one a tape goes around); -1 when none does.
  int FindContaining(const Eigen::Vector2d& point_in_plane) const;
};

struct SlicerOptions {
  // Contours with a shorter polyline are dropped: only a plane through a vertex whose neighbours
  // all lie below it makes such loops, of zero length; 0.1 mm is far below any body feature.
  double min_contour_perimeter_m = 1e-4;
};

// Slices a fixed triangle mesh with planes. Construction builds the edge table once (the topology
// is shared by every shape of a body model); Slice() allocates nothing once its buffers have grown.
class MeshSlicer {
 public:
  MeshSlicer(std::span<const Eigen::Vector3i> triangles, int num_vertices,
             const SlicerOptions& options = {});

  // Cross-section of the triangles `triangle_ids` (indices into the constructor's list) of the
  // mesh with vertex positions `vertices` (3V: x0 y0 z0 x1 ...) by `plane`, into `section`.
  void Slice(const Eigen::VectorXd& vertices, std::span<const int> triangle_ids,
             const SlicePlane& plane, CrossSection& section);

  int num_edges() const { return static_cast<int>(edge_vertices_.size()); }
  // Number of mesh edges used by exactly one triangle (holes and open borders); 0 for a watertight
  // mesh.
  int CountBoundaryEdges() const;

 private:
  struct Segment {
    int edge[2];
  };
  int OtherSegment(int edge, int segment) const;
  void AddIncidence(int edge, int segment, const Eigen::VectorXd& vertices,
                    const SlicePlane& plane);

  SlicerOptions options_;
  int num_vertices_;
  std::vector<Eigen::Vector3i> triangles_;
  std::vector<Eigen::Vector3i> triangle_edges_;  // edge k joins corners k and (k + 1) % 3
  std::vector<Eigen::Vector2i> edge_vertices_;   // lower vertex index first
  std::vector<int> edge_triangle_count_;
  // Per-slice scratch, one record per edge (one cache line, touched together); `stamp` marks the
  // records this slice wrote, so nothing is cleared between slices.
  struct EdgeCrossing {
    Eigen::Vector2d point;       // where the plane crosses the edge, in-plane coordinates
    int segments[2] = {-1, -1};  // the (up to two) segments through it, -1 when absent
    std::uint32_t stamp = 0;
  };
  std::vector<EdgeCrossing> crossing_;
  std::uint32_t stamp_ = 0;
  std::vector<Segment> segments_;
  std::vector<std::uint8_t> visited_;
};

// Triangles grouped into horizontal bands of fixed height by the Y range they span, so that a
// horizontal slice visits only the triangles of one band (bucketing by height once per shape).
class HeightIndex {
 public:
  // Indexes `triangle_ids` of the mesh (vertices 3V) in bands of `band_m` metres (> 0).
  void Build(const Eigen::VectorXd& vertices, std::span<const Eigen::Vector3i> triangles,
             std::span<const int> triangle_ids, double band_m);
  // Every indexed triangle that may cross the plane y = height (a superset of those that do).
  std::span<const int> Candidates(double height) const;

 private:
  int Band(double height) const;
  double low_ = 0;
  double band_m_ = 1;
  std::vector<int> offsets_;  // CSR: band b holds ids_[offsets_[b], offsets_[b + 1])
  std::vector<int> ids_;
  std::vector<int> fill_;
  std::vector<std::pair<double, double>> range_;  // build scratch: Y range, then band range
};

}  // namespace bodies
