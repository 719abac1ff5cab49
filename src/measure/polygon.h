#pragma once

// Planar polygon geometry for measurements: the convex-hull perimeter of a cross-section (what a
// tape measure spans, DESIGN.md "Measurements"), polyline lengths, areas and point containment.
// Points are 2D in-plane coordinates (metres); a polygon is its vertex list, implicitly closed.

#include <Eigen/Core>
#include <span>
#include <vector>

namespace bodies {

// Perimeter of the convex hull of `points` (Andrew's monotone chain). Degenerate sets follow the
// tape picture: no or one point gives 0, collinear points give twice their extent. `scratch` is
// reused between calls so that a hot loop does not allocate.
double ConvexHullPerimeter(std::span<const Eigen::Vector2d> points,
                           std::vector<Eigen::Vector2d>& scratch);
double ConvexHullPerimeter(std::span<const Eigen::Vector2d> points);

// Length of the polyline through `points`; with `closed`, the segment back to the first point too.
double PolylineLength(std::span<const Eigen::Vector2d> points, bool closed);

// Unsigned area of the polygon (shoelace formula).
double PolygonArea(std::span<const Eigen::Vector2d> polygon);

// Whether `point` lies inside the polygon (even-odd crossing rule; points exactly on the boundary
// may go either way).
bool PolygonContains(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& point);

}  // namespace bodies
