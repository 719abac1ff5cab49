#include "measure/polygon.h"

#include <algorithm>
#include <cmath>

namespace bodies {
namespace {

// z component of (a - o) x (b - o): > 0 when o -> a -> b turns counter-clockwise.
double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

double ConvexHullPerimeter(std::span<const Eigen::Vector2d> points,
                           std::vector<Eigen::Vector2d>& scratch) {
  const std::size_t n = points.size();
  if (n < 2) return 0.0;
  scratch.assign(points.begin(), points.end());
  std::sort(scratch.begin(), scratch.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  // Monotone chain, hull written in place into the front of a second half of the buffer: lower
  // hull left to right, then upper hull right to left. Collinear points are dropped (<= 0).
  const std::size_t sorted = scratch.size();
  scratch.resize(3 * sorted);
  Eigen::Vector2d* hull = scratch.data() + sorted;
  std::size_t k = 0;
  for (std::size_t i = 0; i < sorted; ++i) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], scratch[i]) <= 0) --k;
    hull[k++] = scratch[i];
  }
  for (std::size_t i = sorted - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && Cross(hull[k - 2], hull[k - 1], scratch[i]) <= 0) --k;
    hull[k++] = scratch[i];
  }
  // hull[k - 1] repeats hull[0]; the closed polyline over hull[0..k-1) is the perimeter.
  double perimeter = 0.0;
  for (std::size_t i = 0; i + 1 < k; ++i) perimeter += (hull[i + 1] - hull[i]).norm();
  return perimeter;
}

double ConvexHullPerimeter(std::span<const Eigen::Vector2d> points) {
  std::vector<Eigen::Vector2d> scratch;
  return ConvexHullPerimeter(points, scratch);
}

double PolylineLength(std::span<const Eigen::Vector2d> points, bool closed) {
  double length = 0.0;
  for (std::size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  if (closed && points.size() > 2) length += (points.front() - points.back()).norm();
  return length;
}

double PolygonArea(std::span<const Eigen::Vector2d> polygon) {
  const std::size_t n = polygon.size();
  double twice = 0.0;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    twice += polygon[j].x() * polygon[i].y() - polygon[i].x() * polygon[j].y();
  }
  return 0.5 * std::abs(twice);
}

bool PolygonContains(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& point) {
  const std::size_t n = polygon.size();
  bool inside = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > point.y()) != (b.y() > point.y())) {
      const double x_cross = a.x() + (point.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (point.x() < x_cross) inside = !inside;
    }
  }
  return inside;
}

}  // namespace bodies
