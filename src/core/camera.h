#pragma once

// Pinhole camera in the OpenCV convention: x right, y down, z forward (metres).

#include <Eigen/Core>

namespace bodies {

struct PinholeCamera {
  int width = 640;
  int height = 480;
  double fx = 570.3;  // Kinect v1 depth camera (DESIGN.md, sequence.json example)
  double fy = 570.3;
  double cx = 319.5;
  double cy = 239.5;

  // Pixel coordinates (u right, v down) of a point in the camera frame; z must be > 0.
  Eigen::Vector2d Project(const Eigen::Vector3d& point_in_camera) const {
    return {fx * point_in_camera.x() / point_in_camera.z() + cx,
            fy * point_in_camera.y() / point_in_camera.z() + cy};
  }
  // The camera-frame point at depth z (along the optical axis) seen at pixel (u, v).
  Eigen::Vector3d Unproject(double u, double v, double z) const {
    return {(u - cx) * z / fx, (v - cy) * z / fy, z};
  }
  bool Contains(double u, double v) const { return u >= 0 && v >= 0 && u < width && v < height; }
  // Throws InputError (naming `source`) when sizes or focal lengths are not usable.
  void Check(const char* source) const;
};

}  // namespace bodies
