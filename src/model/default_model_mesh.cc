#include "model/default_model_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>

#include "core/error.h"
#include "core/parallel.h"

namespace bodies::default_model {
namespace {

// Grid values closer to zero than this fraction of the spacing are pushed off zero, so that no
// surface vertex sits exactly on a grid point (which would make zero-area triangles).
constexpr double kZeroGuard = 1e-4;

// Cube corners (bit 0 = x, bit 1 = y, bit 2 = z) and the six tetrahedra around the diagonal
// 0 -> 7. Each follows a monotone path along cube edges, so neighbouring cubes split their shared
// face along the same diagonal and the tetrahedra fill space conformingly.
constexpr std::array<std::array<int, 4>, 6> kTetrahedra = {
    {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7}, {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}}};

struct Grid {
  int nx, ny, nz;
  Eigen::Vector3d origin;
  double spacing;
  long Index(int i, int j, int k) const {
    return i + static_cast<long>(nx) * (j + static_cast<long>(ny) * k);
  }
};

// Vertex lists of each vertex's triangles (CSR over the live triangles).
struct Adjacency {
  std::vector<int> offset;
  std::vector<int> triangles;
};

Adjacency BuildAdjacency(const std::vector<Eigen::Vector3i>& triangles,
                         const std::vector<char>& alive, int num_vertices) {
  Adjacency adj;
  adj.offset.assign(num_vertices + 1, 0);
  for (int t = 0; t < static_cast<int>(triangles.size()); ++t) {
    if (!alive[t]) continue;
    for (int c = 0; c < 3; ++c) ++adj.offset[triangles[t][c] + 1];
  }
  std::partial_sum(adj.offset.begin(), adj.offset.end(), adj.offset.begin());
  adj.triangles.resize(adj.offset.back());
  std::vector<int> fill(adj.offset.begin(), adj.offset.end() - 1);
  for (int t = 0; t < static_cast<int>(triangles.size()); ++t) {
    if (!alive[t]) continue;
    for (int c = 0; c < 3; ++c) adj.triangles[fill[triangles[t][c]]++] = t;
  }
  return adj;
}

Eigen::Vector3d Normal(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       const Eigen::Vector3d& c) {
  return (b - a).cross(c - a);
}

void Neighbours(const Adjacency& adj, const std::vector<Eigen::Vector3i>& triangles, int v,
                std::vector<int>& out) {
  out.clear();
  for (int k = adj.offset[v]; k < adj.offset[v + 1]; ++k) {
    for (int c = 0; c < 3; ++c) {
      const int n = triangles[adj.triangles[k]][c];
      if (n != v && std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
    }
  }
}

}  // namespace

TriangleMesh ExtractIsoSurface(const ScalarField& field, const Eigen::Vector3d& box_min,
                               const Eigen::Vector3d& box_max, double spacing_m, double lipschitz) {
  Grid g;
  g.origin = box_min;
  g.spacing = spacing_m;
  const Eigen::Vector3d extent = box_max - box_min;
  g.nx = static_cast<int>(std::ceil(extent.x() / spacing_m)) + 1;
  g.ny = static_cast<int>(std::ceil(extent.y() / spacing_m)) + 1;
  g.nz = static_cast<int>(std::ceil(extent.z() / spacing_m)) + 1;
  std::vector<double> values(static_cast<std::size_t>(g.nx) * g.ny * g.nz);
  const double guard = kZeroGuard * spacing_m;
  // A point farther than this from the surface has no crossing cube among its neighbours (the
  // cube diagonal is sqrt(3) spacings), so its exact value is never interpolated.
  const double safe = 2.0 * lipschitz * spacing_m;
  ParallelFor(g.nz, 1, [&](std::size_t begin, std::size_t end) {
    for (int k = static_cast<int>(begin); k < static_cast<int>(end); ++k) {
      for (int j = 0; j < g.ny; ++j) {
        for (int i = 0; i < g.nx;) {
          const Eigen::Vector3d x = g.origin + spacing_m * Eigen::Vector3d(i, j, k);
          double f = field(x);
          if (std::abs(f) < guard) f = f < 0 ? -guard : guard;
          values[g.Index(i, j, k)] = f;
          ++i;
          // |F| >= |f| - lipschitz * distance: fill the following points with that lower bound
          // while it stays above the safe distance (no cube touching them crosses the surface).
          const double sign = f < 0 ? -1.0 : 1.0;
          for (double bound = std::abs(f) - lipschitz * spacing_m; bound > safe && i < g.nx;
               bound -= lipschitz * spacing_m, ++i) {
            values[g.Index(i, j, k)] = sign * bound;
          }
        }
      }
    }
  });

  TriangleMesh mesh;
  std::unordered_map<std::uint64_t, int> edge_vertex;
  const std::uint64_t total = values.size();
  auto position = [&](long index) {
    const long i = index % g.nx;
    const long j = (index / g.nx) % g.ny;
    const long k = index / (static_cast<long>(g.nx) * g.ny);
    return Eigen::Vector3i(static_cast<int>(i), static_cast<int>(j), static_cast<int>(k));
  };
  auto vertex_on = [&](long a, long b) {
    const std::uint64_t key = static_cast<std::uint64_t>(std::min(a, b)) * total +
                              static_cast<std::uint64_t>(std::max(a, b));
    const auto [it, inserted] =
        edge_vertex.try_emplace(key, static_cast<int>(mesh.vertices.size()));
    if (inserted) {
      const double fa = values[a];
      const double fb = values[b];
      const double s = fa / (fa - fb);
      const Eigen::Vector3d pa = g.origin + spacing_m * position(a).cast<double>();
      const Eigen::Vector3d pb = g.origin + spacing_m * position(b).cast<double>();
      mesh.vertices.push_back(pa + s * (pb - pa));
    }
    return it->second;
  };
  auto orientation = [&](long p0, long p1, long p2, long p3) {
    const Eigen::Vector3i a = position(p0);
    const Eigen::Matrix3i m{
        {position(p1).x() - a.x(), position(p2).x() - a.x(), position(p3).x() - a.x()},
        {position(p1).y() - a.y(), position(p2).y() - a.y(), position(p3).y() - a.y()},
        {position(p1).z() - a.z(), position(p2).z() - a.z(), position(p3).z() - a.z()}};
    return m.determinant();
  };

  for (int k = 0; k + 1 < g.nz; ++k) {
    for (int j = 0; j + 1 < g.ny; ++j) {
      for (int i = 0; i + 1 < g.nx; ++i) {
        std::array<long, 8> corner;
        int inside = 0;
        for (int c = 0; c < 8; ++c) {
          corner[c] = g.Index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          inside += values[corner[c]] < 0 ? 1 : 0;
        }
        if (inside == 0 || inside == 8) continue;
        for (const auto& tet : kTetrahedra) {
          std::array<long, 4> in, out;
          int n_in = 0;
          int n_out = 0;
          for (const int c : tet) {
            if (values[corner[c]] < 0) {
              in[n_in++] = corner[c];
            } else {
              out[n_out++] = corner[c];
            }
          }
          if (n_in == 0 || n_out == 0) continue;
          if (n_in == 1 || n_in == 3) {
            // Lone corner L and the others A, B, C ordered so that (L, A, B, C) is positive: then
            // (eLA, eLB, eLC) faces away from L.
            const long lone = n_in == 1 ? in[0] : out[0];
            std::array<long, 3> rest = n_in == 1 ? std::array<long, 3>{out[0], out[1], out[2]}
                                                 : std::array<long, 3>{in[0], in[1], in[2]};
            if (orientation(lone, rest[0], rest[1], rest[2]) < 0) std::swap(rest[0], rest[1]);
            const int e0 = vertex_on(lone, rest[0]);
            const int e1 = vertex_on(lone, rest[1]);
            const int e2 = vertex_on(lone, rest[2]);
            // Away from an inside lone corner is outward; away from an outside one is inward.
            if (n_in == 1) {
              mesh.triangles.emplace_back(e0, e1, e2);
            } else {
              mesh.triangles.emplace_back(e0, e2, e1);
            }
          } else {
            // Inside a, b and outside c, d with (a, b, c, d) positive: the quad
            // (eac, ead, ebd, ebc) faces from {a, b} towards {c, d}, i.e. outward.
            long c = out[0];
            long d = out[1];
            if (orientation(in[0], in[1], c, d) < 0) std::swap(c, d);
            const int eac = vertex_on(in[0], c);
            const int ead = vertex_on(in[0], d);
            const int ebd = vertex_on(in[1], d);
            const int ebc = vertex_on(in[1], c);
            mesh.triangles.emplace_back(eac, ead, ebd);
            mesh.triangles.emplace_back(eac, ebd, ebc);
          }
        }
      }
    }
  }
  return mesh;
}

void Simplify(TriangleMesh& mesh, const SurfaceProjector& project, const SimplifyOptions& options) {
  const int nv = static_cast<int>(mesh.vertices.size());
  std::vector<char> vertex_alive(nv, 1);
  std::vector<char> triangle_alive(mesh.triangles.size(), 1);
  double area = 0;
  for (const auto& t : mesh.triangles) {
    area += 0.5 * Normal(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]).norm();
  }
  // About two triangles per vertex on a closed surface; equilateral edge of the mean area.
  const double target_edge =
      std::sqrt(4.0 * area / (2.0 * options.target_vertices) / std::sqrt(3.0));
  const double max_edge = options.max_edge_factor * target_edge;
  const double min_cos = std::cos(options.max_normal_turn_radians);
  int alive_count = nv;

  struct Edge {
    double length;
    int a, b;
  };
  std::vector<Edge> edges;
  std::vector<char> locked;
  std::vector<int> na, nb;
  while (alive_count > options.target_vertices) {
    const Adjacency adj = BuildAdjacency(mesh.triangles, triangle_alive, nv);
    edges.clear();
    for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
      if (!triangle_alive[t]) continue;
      for (int c = 0; c < 3; ++c) {
        const int a = mesh.triangles[t][c];
        const int b = mesh.triangles[t][(c + 1) % 3];
        if (a < b) edges.push_back({(mesh.vertices[a] - mesh.vertices[b]).norm(), a, b});
      }
    }
    std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
      return x.length != y.length ? x.length < y.length : (x.a != y.a ? x.a < y.a : x.b < y.b);
    });
    locked.assign(nv, 0);
    int collapsed = 0;
    for (const Edge& e : edges) {
      if (alive_count - collapsed <= options.target_vertices) break;
      if (e.length > max_edge) break;
      if (locked[e.a] || locked[e.b]) continue;
      Neighbours(adj, mesh.triangles, e.a, na);
      Neighbours(adj, mesh.triangles, e.b, nb);
      // Link condition: the only common neighbours are the two apexes of the edge's triangles.
      int common = 0;
      for (const int v : na) common += std::find(nb.begin(), nb.end(), v) != nb.end() ? 1 : 0;
      if (common != 2) continue;
      const Eigen::Vector3d merged = project(0.5 * (mesh.vertices[e.a] + mesh.vertices[e.b]));
      bool ok = true;
      for (const int v : {e.a, e.b}) {
        for (int k = adj.offset[v]; k < adj.offset[v + 1] && ok; ++k) {
          const Eigen::Vector3i& t = mesh.triangles[adj.triangles[k]];
          const bool has_a = (t.array() == e.a).any();
          const bool has_b = (t.array() == e.b).any();
          if (has_a && has_b) continue;
          std::array<Eigen::Vector3d, 3> p;
          for (int c = 0; c < 3; ++c) p[c] = t[c] == v ? merged : mesh.vertices[t[c]];
          const Eigen::Vector3d before =
              Normal(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
          const Eigen::Vector3d after = Normal(p[0], p[1], p[2]);
          if (!(after.dot(before) > min_cos * after.norm() * before.norm())) ok = false;
          for (int c = 0; c < 3; ++c) {
            if (t[c] != v && (mesh.vertices[t[c]] - merged).norm() > max_edge) ok = false;
          }
        }
      }
      if (!ok) continue;
      for (int k = adj.offset[e.b]; k < adj.offset[e.b + 1]; ++k) {
        const int t = adj.triangles[k];
        Eigen::Vector3i& tri = mesh.triangles[t];
        if ((tri.array() == e.a).any()) {
          triangle_alive[t] = 0;
        } else {
          for (int c = 0; c < 3; ++c) {
            if (tri[c] == e.b) tri[c] = e.a;
          }
        }
      }
      mesh.vertices[e.a] = merged;
      vertex_alive[e.b] = 0;
      locked[e.a] = locked[e.b] = 1;
      for (const int v : na) locked[v] = 1;
      for (const int v : nb) locked[v] = 1;
      ++collapsed;
    }
    alive_count -= collapsed;
    if (collapsed == 0) break;
  }

  // Compact.
  std::vector<int> new_index(nv, -1);
  std::vector<Eigen::Vector3d> vertices;
  vertices.reserve(alive_count);
  for (int v = 0; v < nv; ++v) {
    if (vertex_alive[v]) {
      new_index[v] = static_cast<int>(vertices.size());
      vertices.push_back(mesh.vertices[v]);
    }
  }
  std::vector<Eigen::Vector3i> triangles;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (!triangle_alive[t]) continue;
    const Eigen::Vector3i& tri = mesh.triangles[t];
    triangles.emplace_back(new_index[tri[0]], new_index[tri[1]], new_index[tri[2]]);
  }
  mesh.vertices = std::move(vertices);
  mesh.triangles = std::move(triangles);
}

void Relax(TriangleMesh& mesh, const SurfaceProjector& project, int iterations, double step) {
  const int nv = static_cast<int>(mesh.vertices.size());
  const Adjacency adj =
      BuildAdjacency(mesh.triangles, std::vector<char>(mesh.triangles.size(), 1), nv);
  std::vector<std::vector<int>> neighbours(nv);
  for (int v = 0; v < nv; ++v) Neighbours(adj, mesh.triangles, v, neighbours[v]);
  std::vector<Eigen::Vector3d> next(nv);
  std::vector<Eigen::Vector3d> normal(nv);
  for (int it = 0; it < iterations; ++it) {
    std::fill(normal.begin(), normal.end(), Eigen::Vector3d::Zero());
    for (const auto& t : mesh.triangles) {
      // Area-weighted: the cross product's length is twice the area.
      const Eigen::Vector3d n =
          Normal(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
      for (int c = 0; c < 3; ++c) normal[t[c]] += n;
    }
    ParallelFor(nv, 256, [&](std::size_t begin, std::size_t end) {
      for (std::size_t v = begin; v < end; ++v) {
        Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
        for (const int n : neighbours[v]) centroid += mesh.vertices[n];
        centroid /= static_cast<double>(neighbours[v].size());
        const Eigen::Vector3d x = mesh.vertices[v];
        const Eigen::Vector3d n = normal[v].normalized();
        Eigen::Vector3d move = centroid - x;
        move -= n * n.dot(move);
        next[v] = project(x + step * move);
      }
    });
    mesh.vertices.swap(next);
  }
}

}  // namespace bodies::default_model
