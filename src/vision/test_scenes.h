#pragma once

// Analytic depth scenes for the vision tests and benchmark (not part of the library): planes,
// spheres, vertical-or-tilted cylinders and oriented boxes, ray cast exactly per pixel centre,
// then a Kinect v1 model (DESIGN.md): grazing-angle dropout, disparity quantization to 1/8 px
// (z = b f / d, b = 0.075 m, f = 580 px) and seeded axial Gaussian noise.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/camera.h"
#include "core/image.h"

namespace bodies::testing_scenes {

struct Plane {
  Eigen::Vector3d normal;  // unit
  double offset = 0.0;     // normal . x + offset = 0
};
struct Sphere {
  Eigen::Vector3d centre;
  double radius = 0.0;
};
struct Cylinder {  // finite, open (no caps)
  Eigen::Vector3d base;
  Eigen::Vector3d axis;  // unit
  double radius = 0.0;
  double length = 0.0;
};
struct Box {
  Eigen::Vector3d centre;
  Eigen::Matrix3d axes =
      Eigen::Matrix3d::Identity();  // columns: the box's axes in the camera frame
  Eigen::Vector3d half_size;
};

struct Scene {
  std::vector<Plane> planes;
  std::vector<Sphere> spheres;
  std::vector<Cylinder> cylinders;
  std::vector<Box> boxes;
};

struct NoiseOptions {
  bool quantize = true;            // disparity quantization (Kinect v1)
  double axial_sigma_scale = 0.0;  // times the Nguyen et al. sigma_z (0 = none)
  double max_grazing_rad = 1.309;  // 75 degrees: surfaces seen more obliquely return nothing
  double depth_scale = 0.001;      // metres per depth unit
  unsigned seed = 1;
};

struct Rendered {
  Image<std::uint16_t> depth;
  Image<float> true_depth_m;            // exact, 0 where nothing or dropped
  Image<Eigen::Vector3f> true_normals;  // facing the camera
  Image<std::int32_t> object;           // -1 none; planes, then spheres, cylinders, boxes
};

// The camera's default intrinsics (570.3 px, 640x480).
PinholeCamera DefaultCamera();

Rendered Render(const Scene& scene, const PinholeCamera& camera, const NoiseOptions& noise);

// Floor seen by a camera `height` m above it, pitched down by `tilt_rad` (OpenCV frame: up is
// -y rotated about x by the tilt).
Plane FloorPlane(double camera_height_m, double tilt_rad);
// Unit up vector for that camera.
Eigen::Vector3d UpVector(double tilt_rad);

// Index of object kinds in Rendered::object.
inline int PlaneId(const Scene&, int i) { return i; }
inline int SphereId(const Scene& s, int i) { return static_cast<int>(s.planes.size()) + i; }
inline int CylinderId(const Scene& s, int i) {
  return static_cast<int>(s.planes.size() + s.spheres.size()) + i;
}
inline int BoxId(const Scene& s, int i) {
  return static_cast<int>(s.planes.size() + s.spheres.size() + s.cylinders.size()) + i;
}

// Angle in radians between two non-zero vectors.
double AngleBetween(const Eigen::Vector3f& a, const Eigen::Vector3f& b);

}  // namespace bodies::testing_scenes
