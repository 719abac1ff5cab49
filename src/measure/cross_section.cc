#include "measure/cross_section.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/error.h"
#include "measure/polygon.h"

namespace bodies {

SlicePlane SlicePlane::Horizontal(double height) {
  SlicePlane plane;
  plane.origin = Eigen::Vector3d(0, height, 0);
  return plane;
}

SlicePlane SlicePlane::Through(const Eigen::Vector3d& origin, const Eigen::Vector3d& normal) {
  BODIES_CHECK(normal.squaredNorm() > 0 && normal.allFinite(), "plane normal must be non-zero");
  SlicePlane plane;
  plane.origin = origin;
  plane.normal = normal.normalized();
  int least = 0;
  plane.normal.cwiseAbs().minCoeff(&least);
  const Eigen::Vector3d axis = Eigen::Vector3d::Unit(least);
  plane.u = (axis - axis.dot(plane.normal) * plane.normal).normalized();
  plane.v = plane.normal.cross(plane.u);
  return plane;
}

Eigen::Vector2d SlicePlane::ToPlane(const Eigen::Vector3d& point_in_model) const {
  const Eigen::Vector3d offset = point_in_model - origin;
  return {offset.dot(u), offset.dot(v)};
}

Eigen::Vector3d SlicePlane::ToModel(const Eigen::Vector2d& point_in_plane) const {
  return origin + point_in_plane.x() * u + point_in_plane.y() * v;
}

std::span<const Eigen::Vector2d> CrossSection::Points(int contour) const {
  const Contour& c = contours[contour];
  return std::span<const Eigen::Vector2d>(points.data() + c.begin, c.end - c.begin);
}

int CrossSection::FindContaining(const Eigen::Vector2d& point_in_plane) const {
  int best = -1;
  double best_area = -1;
  for (int c = 0; c < size(); ++c) {
    const auto polygon = Points(c);
    if (!PolygonContains(polygon, point_in_plane)) continue;
    const double area = PolygonArea(polygon);
    if (area > best_area) {
      best = c;
      best_area = area;
    }
  }
  return best;
}

MeshSlicer::MeshSlicer(std::span<const Eigen::Vector3i> triangles, int num_vertices,
                       const SlicerOptions& options)
    : options_(options),
      num_vertices_(num_vertices),
      triangles_(triangles.begin(), triangles.end()) {
  // Unique edges: sort the 3T (lower vertex, upper vertex) keys once.
  const std::size_t corners = 3 * triangles_.size();
  std::vector<std::pair<std::uint64_t, int>> keys(corners);
  for (std::size_t t = 0; t < triangles_.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint64_t>(triangles_[t][k]);
      const auto b = static_cast<std::uint64_t>(triangles_[t][(k + 1) % 3]);
      BODIES_CHECK(a < static_cast<std::uint64_t>(num_vertices) &&
                       b < static_cast<std::uint64_t>(num_vertices),
                   "triangle index out of range");
      keys[3 * t + k] = {(std::min(a, b) << 32) | std::max(a, b), static_cast<int>(3 * t + k)};
    }
  }
  std::sort(keys.begin(), keys.end());
  triangle_edges_.resize(triangles_.size());
  for (std::size_t i = 0; i < corners; ++i) {
    if (i == 0 || keys[i].first != keys[i - 1].first) {
      edge_vertices_.emplace_back(static_cast<int>(keys[i].first >> 32),
                                  static_cast<int>(keys[i].first & 0xffffffffu));
      edge_triangle_count_.push_back(0);
    }
    const int edge = static_cast<int>(edge_vertices_.size()) - 1;
    ++edge_triangle_count_[edge];
    triangle_edges_[keys[i].second / 3][keys[i].second % 3] = edge;
  }
  crossing_.resize(edge_vertices_.size());
}

int MeshSlicer::CountBoundaryEdges() const {
  return static_cast<int>(std::count(edge_triangle_count_.begin(), edge_triangle_count_.end(), 1));
}

void MeshSlicer::AddIncidence(int edge, int segment, const Eigen::VectorXd& vertices,
                              const SlicePlane& plane) {
  EdgeCrossing& crossing = crossing_[edge];
  if (crossing.stamp != stamp_) {
    crossing.stamp = stamp_;
    crossing.segments[0] = segment;
    crossing.segments[1] = -1;
    // The crossing point, computed once per edge from its ordered end points, so that both
    // triangles of the edge share it exactly. d_a and d_b have opposite signs (one >= 0, one < 0).
    const Eigen::Vector3d a = vertices.segment<3>(3 * edge_vertices_[edge][0]);
    const Eigen::Vector3d b = vertices.segment<3>(3 * edge_vertices_[edge][1]);
    const double d_a = (a - plane.origin).dot(plane.normal);
    const double d_b = (b - plane.origin).dot(plane.normal);
    const double t = d_a / (d_a - d_b);
    crossing.point = plane.ToPlane(a + t * (b - a));
  } else if (crossing.segments[1] < 0) {
    crossing.segments[1] = segment;
  }
}

int MeshSlicer::OtherSegment(int edge, int segment) const {
  const int first = crossing_[edge].segments[0];
  const int second = crossing_[edge].segments[1];
  if (first == segment) return second;
  if (second == segment) return first;
  return -1;  // a segment beyond the second at a non-manifold edge: its chain ends here
}

void MeshSlicer::Slice(const Eigen::VectorXd& vertices, std::span<const int> triangle_ids,
                       const SlicePlane& plane, CrossSection& section) {
  BODIES_CHECK(vertices.size() == 3 * num_vertices_, "vertex array size");
  section.plane = plane;
  section.points.clear();
  section.contours.clear();
  segments_.clear();
  if (++stamp_ == 0) {  // wrapped around: forget every old mark
    for (EdgeCrossing& crossing : crossing_) crossing.stamp = 0;
    stamp_ = 1;
  }

  for (const int t : triangle_ids) {
    const Eigen::Vector3i& tri = triangles_[t];
    bool above[3];
    for (int k = 0; k < 3; ++k) {
      above[k] = (vertices.segment<3>(3 * tri[k]) - plane.origin).dot(plane.normal) >= 0;
    }
    if (above[0] == above[1] && above[1] == above[2]) continue;
    Segment segment{};
    int found = 0;
    for (int k = 0; k < 3; ++k) {
      if (above[k] != above[(k + 1) % 3]) segment.edge[found++] = triangle_edges_[t][k];
    }
    const int id = static_cast<int>(segments_.size());
    segments_.push_back(segment);
    AddIncidence(segment.edge[0], id, vertices, plane);
    AddIncidence(segment.edge[1], id, vertices, plane);
  }

  const int num_segments = static_cast<int>(segments_.size());
  visited_.assign(num_segments, 0);
  auto other_edge = [&](int segment, int edge) {
    return segments_[segment].edge[0] == edge ? segments_[segment].edge[1]
                                              : segments_[segment].edge[0];
  };
  for (int seed = 0; seed < num_segments; ++seed) {
    if (visited_[seed]) continue;
    // Walk backwards from the seed to an end of its chain (or all the way round a loop), so that
    // an open chain is emitted whole from one end.
    int start = seed;
    int start_edge = segments_[seed].edge[0];
    for (int steps = 0; steps < num_segments; ++steps) {
      const int previous = OtherSegment(start_edge, start);
      if (previous < 0 || previous == seed || visited_[previous]) break;
      start_edge = other_edge(previous, start_edge);
      start = previous;
    }
    CrossSection::Contour contour;
    contour.begin = static_cast<int>(section.points.size());
    contour.closed = false;
    section.points.push_back(crossing_[start_edge].point);
    int segment = start;
    int edge = start_edge;
    while (true) {
      visited_[segment] = 1;
      edge = other_edge(segment, edge);
      const int next = OtherSegment(edge, segment);
      if (next == start) {
        contour.closed = true;  // back at the first point: do not repeat it
        break;
      }
      section.points.push_back(crossing_[edge].point);
      if (next < 0 || visited_[next]) break;
      segment = next;
    }
    contour.end = static_cast<int>(section.points.size());
    const std::span<const Eigen::Vector2d> points(section.points.data() + contour.begin,
                                                  contour.end - contour.begin);
    if (PolylineLength(points, contour.closed) < options_.min_contour_perimeter_m) {
      section.points.resize(contour.begin);
      continue;
    }
    section.contours.push_back(contour);
  }
}

void HeightIndex::Build(const Eigen::VectorXd& vertices, std::span<const Eigen::Vector3i> triangles,
                        std::span<const int> triangle_ids, double band_m) {
  BODIES_CHECK(band_m > 0, "height band must be positive");
  band_m_ = band_m;
  // Y range of every indexed triangle, then a counting sort into bands (a triangle spanning
  // several bands is listed in each).
  range_.resize(triangle_ids.size());
  low_ = std::numeric_limits<double>::infinity();
  double high = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < triangle_ids.size(); ++i) {
    const Eigen::Vector3i& tri = triangles[triangle_ids[i]];
    const double y0 = vertices[3 * tri[0] + 1];
    const double y1 = vertices[3 * tri[1] + 1];
    const double y2 = vertices[3 * tri[2] + 1];
    range_[i] = {std::min({y0, y1, y2}), std::max({y0, y1, y2})};
    low_ = std::min(low_, range_[i].first);
    high = std::max(high, range_[i].second);
  }
  if (triangle_ids.empty()) low_ = high = 0;
  const int bands = static_cast<int>((high - low_) / band_m_) + 1;
  offsets_.assign(bands + 1, 0);
  for (auto& [lo, hi] : range_) {
    const int first = Band(lo);
    const int last = Band(hi);
    for (int b = first; b <= last; ++b) ++offsets_[b + 1];
    // Keep the band numbers for the second pass (exact small integers in a double).
    lo = first;
    hi = last;
  }
  for (int b = 0; b < bands; ++b) offsets_[b + 1] += offsets_[b];
  ids_.resize(offsets_[bands]);
  fill_.assign(offsets_.begin(), offsets_.end() - 1);
  for (std::size_t i = 0; i < triangle_ids.size(); ++i) {
    const int last = static_cast<int>(range_[i].second);
    for (int b = static_cast<int>(range_[i].first); b <= last; ++b) {
      ids_[fill_[b]++] = triangle_ids[i];
    }
  }
}

int HeightIndex::Band(double height) const {
  const int bands = static_cast<int>(offsets_.size()) - 1;
  const double band = std::floor((height - low_) / band_m_);
  if (!(band >= 0)) return 0;
  return static_cast<int>(std::min<double>(band, bands - 1));
}

std::span<const int> HeightIndex::Candidates(double height) const {
  if (offsets_.size() < 2) return {};
  const int band = Band(height);
  return std::span<const int>(ids_.data() + offsets_[band], offsets_[band + 1] - offsets_[band]);
}

}  // namespace bodies
