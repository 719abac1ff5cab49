#include "vision/test_scenes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace bodies::testing_scenes {
namespace {

constexpr double kBaselineM = 0.075;
constexpr double kFocalPx = 580.0;
constexpr double kSubpixel = 8.0;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kEpsilon = 1e-12;

struct Hit {
  double t = kInfinity;  // ray parameter; the ray is t * (x/z, y/z, 1), so t is the depth z
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  int object = -1;
};

void HitPlane(const Plane& plane, const Eigen::Vector3d& ray, int id, Hit* hit) {
  const double denom = plane.normal.dot(ray);
  if (std::abs(denom) < kEpsilon) return;
  const double t = -plane.offset / denom;
  if (t > 0 && t < hit->t) *hit = {t, plane.normal, id};
}

void HitSphere(const Sphere& sphere, const Eigen::Vector3d& ray, int id, Hit* hit) {
  const double a = ray.squaredNorm();
  const double b = -2.0 * ray.dot(sphere.centre);
  const double c = sphere.centre.squaredNorm() - sphere.radius * sphere.radius;
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return;
  const double t = (-b - std::sqrt(disc)) / (2 * a);
  if (t > 0 && t < hit->t) *hit = {t, (t * ray - sphere.centre).normalized(), id};
}

void HitCylinder(const Cylinder& cylinder, const Eigen::Vector3d& ray, int id, Hit* hit) {
  // |(t r - base) - ((t r - base) . axis) axis|^2 = radius^2.
  const Eigen::Vector3d rp = ray - ray.dot(cylinder.axis) * cylinder.axis;
  const Eigen::Vector3d bp = -cylinder.base + cylinder.base.dot(cylinder.axis) * cylinder.axis;
  const double a = rp.squaredNorm();
  const double b = 2.0 * rp.dot(bp);
  const double c = bp.squaredNorm() - cylinder.radius * cylinder.radius;
  const double disc = b * b - 4 * a * c;
  if (disc < 0 || a < kEpsilon) return;
  for (const double sign : {-1.0, 1.0}) {
    const double t = (-b + sign * std::sqrt(disc)) / (2 * a);
    if (t <= 0 || t >= hit->t) continue;
    const Eigen::Vector3d rel = t * ray - cylinder.base;
    const double s = rel.dot(cylinder.axis);
    if (s < 0 || s > cylinder.length) continue;
    *hit = {t, (rel - s * cylinder.axis).normalized(), id};
    return;
  }
}

void HitBox(const Box& box, const Eigen::Vector3d& ray, int id, Hit* hit) {
  // Slabs in the box frame.
  const Eigen::Vector3d origin = box.axes.transpose() * (-box.centre);
  const Eigen::Vector3d dir = box.axes.transpose() * ray;
  double t_near = -kInfinity, t_far = kInfinity;
  int near_axis = -1;
  double near_sign = 0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(dir[k]) < kEpsilon) {
      if (std::abs(origin[k]) > box.half_size[k]) return;
      continue;
    }
    double t0 = (-box.half_size[k] - origin[k]) / dir[k];
    double t1 = (box.half_size[k] - origin[k]) / dir[k];
    double sign = -1.0;  // entering through the -k face
    if (t0 > t1) {
      std::swap(t0, t1);
      sign = 1.0;
    }
    if (t0 > t_near) {
      t_near = t0;
      near_axis = k;
      near_sign = sign;
    }
    t_far = std::min(t_far, t1);
  }
  if (t_near > t_far || t_near <= 0 || near_axis < 0 || t_near >= hit->t) return;
  *hit = {t_near, near_sign * box.axes.col(near_axis), id};
}

}  // namespace

PinholeCamera DefaultCamera() { return PinholeCamera{}; }

Plane FloorPlane(double camera_height_m, double tilt_rad) {
  return {UpVector(tilt_rad), camera_height_m};
}

Eigen::Vector3d UpVector(double tilt_rad) {
  // Pitched down, the camera's forward axis points partly down: up . z = -sin(tilt).
  return {0.0, -std::cos(tilt_rad), -std::sin(tilt_rad)};
}

Rendered Render(const Scene& scene, const PinholeCamera& camera, const NoiseOptions& noise) {
  Rendered out;
  out.depth.Resize(camera.width, camera.height, 0);
  out.true_depth_m.Resize(camera.width, camera.height, 0.0f);
  out.true_normals.Resize(camera.width, camera.height, Eigen::Vector3f::Zero());
  out.object.Resize(camera.width, camera.height, -1);
  std::mt19937 rng(noise.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double cos_max_grazing = std::cos(noise.max_grazing_rad);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d ray((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
      Hit hit;
      int id = 0;
      for (const Plane& p : scene.planes) HitPlane(p, ray, id++, &hit);
      for (const Sphere& s : scene.spheres) HitSphere(s, ray, id++, &hit);
      for (const Cylinder& c : scene.cylinders) HitCylinder(c, ray, id++, &hit);
      for (const Box& b : scene.boxes) HitBox(b, ray, id++, &hit);
      const double noise_draw = gauss(rng);  // drawn for every pixel: same stream whatever is hit
      if (hit.object < 0) continue;
      Eigen::Vector3d normal = hit.normal;
      if (normal.dot(ray) > 0) normal = -normal;
      const double cos_angle = -normal.dot(ray.normalized());
      if (cos_angle < cos_max_grazing) continue;
      double z = hit.t;
      out.true_depth_m(u, v) = static_cast<float>(z);
      out.true_normals(u, v) = normal.cast<float>();
      out.object(u, v) = hit.object;
      if (noise.axial_sigma_scale > 0) {
        const double sigma = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
        z += noise.axial_sigma_scale * sigma * noise_draw;
      }
      if (noise.quantize) {
        const double disparity = std::round(kBaselineM * kFocalPx / z * kSubpixel) / kSubpixel;
        z = kBaselineM * kFocalPx / disparity;
      }
      const double units = std::round(z / noise.depth_scale);
      if (units > 0 && units < 65535) out.depth(u, v) = static_cast<std::uint16_t>(units);
    }
  }
  return out;
}

double AngleBetween(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const double c = a.cast<double>().normalized().dot(b.cast<double>().normalized());
  return std::acos(std::clamp(c, -1.0, 1.0));
}

}  // namespace bodies::testing_scenes
