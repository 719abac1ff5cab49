#pragma once

// Readers for the real sensor recordings of ../shared/realdepth/ (its README describes them):
//  - raw depth dumps without a header (Skeltrack's libfreenect frames: 640 x 480 uint16
//    little-endian millimetres);
//  - 16-bit single-channel PNG depth maps of any size (MSR Action3D crops);
//  - MSR Action3D skeleton text ("x y z confidence" per line, a fixed number of joints per frame,
//    metres in the sensor's frame with y up).
// None of them is a bodies-seq/1 folder: they carry no intrinsics or depth scale, which the
// caller supplies. Every reader throws InputError naming the file (and line) on bad input.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/image.h"

namespace bodies {

// A raw depth dump: width * height uint16 values, little-endian, row-major, nothing else.
// InputError naming `path` when it is missing or its size is not 2 * width * height bytes.
// `depth` is reused (no allocation once sized).
void ReadRawDepth16(const std::string& path, int width, int height, Image<std::uint16_t>& depth);

// A 16-bit single-channel PNG (read with OpenCV's IMREAD_UNCHANGED). InputError naming `path`
// when it is missing, not decodable, not 16-bit or not single-channel.
void ReadDepthPng16(const std::string& path, Image<std::uint16_t>& depth);

// MSR Action3D's 20 skeleton joints, in the file's order (from the bones of the dataset's
// drawskt.m: 3 joins 20, 1, 2 and 4; 1-8-10-12 and 2-9-11-13 are the arms; 4-7 the spine to the
// hip centre; 5-14-16-18 and 6-15-17-19 the legs). The dataset does not say which side is the
// person's left: on a01_s01_e01, with the camera that FitCameraToSkeleton fits (unmirrored x), a
// person facing the camera has joints 2-9-11-13 and 6-15-17-19 (1-based) on the camera's +x, their
// left, so those are named left here; FitCameraToSkeleton re-checks it (swap_sides).
constexpr int kMsrJointCount = 20;
const std::array<const char*, kMsrJointCount>& MsrJointNames();
// The MSR joint that stands for a tracker joint (DESIGN.md's 15 names; our hand is the wrist and
// our foot the ankle), or -1 for a name that is not a tracker joint.
int MsrJointForTrackerJoint(const std::string& tracker_joint);

struct SkeletonJoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // as in the file (metres, y up)
  double confidence = 0;
};

// frames[f][j]: joint j of frame f.
struct SkeletonSequence {
  int joints_per_frame = 0;
  std::vector<std::vector<SkeletonJoint>> frames;
};

// Reads "x y z confidence" lines (blank lines ignored), joints_per_frame per frame. InputError
// naming the file and line for a line without four finite numbers or a confidence outside
// [0, 1], and naming the file when the line count is not a positive multiple of
// joints_per_frame.
SkeletonSequence ReadMsrSkeleton(const std::string& path, int joints_per_frame = kMsrJointCount);

// A camera for depth frames that come with a skeleton but no intrinsics (MSR Action3D: a crop of
// unknown offset, units not stated), fitted so that the skeleton lands on the person.
struct SkeletonCameraFit {
  PinholeCamera camera;         // the frames' size, fx = fy, cx, cy fitted
  bool mirror_x = false;        // the file's +x is the camera's -x
  bool swap_sides = false;      // MsrJointNames' left/right are the person's right/left
  double depth_scale = 0;       // metres per raw depth unit
  double joints_on_person = 0;  // fraction of the confident joints projected onto valid depth
  // The same fraction for either choice of mirror_x (how decisive the choice was).
  double joints_on_person_unmirrored = 0;
  double joints_on_person_mirrored = 0;
  int frames_used = 0;
};

struct SkeletonCameraFitOptions {
  // The skeleton's head joint is the head's centre and its ankle joint above the sole; the
  // silhouette's top and bottom rows are the crown and the soles (adult head height ~23 cm,
  // ankle height ~8 cm).
  double head_centre_to_crown_m = 0.11;
  double ankle_to_sole_m = 0.08;
  // Joints at least this confident take part in the side, scale and score tests.
  double min_confidence = 0.5;
  // A Kinect joint lies inside the body, about this far behind the surface the camera sees
  // (half a torso's depth; TrackerOptions::surface_to_centre_depth_m uses the same 10 cm).
  double joint_behind_surface_m = 0.1;
  void Check() const;  // InputError for negative distances or a confidence outside [0, 1]
};

// Fits fx = fy and cy by least squares to the silhouette's top and bottom rows (every valid pixel
// is the person: background removed) against the skeleton's head and ankles, cx to the torso's
// middle column against the spine joint, mirror_x to put more joints on the person, and the
// depth scale from the torso joints' depths against the raw values under them. depth[f] goes
// with skeleton.frames[f] (the shorter of the two counts). InputError naming `source` when
// fewer than two frames show a whole person (crown and soles inside the image) or the fit is
// degenerate.
SkeletonCameraFit FitCameraToSkeleton(const std::vector<Image<std::uint16_t>>& depth,
                                      const SkeletonSequence& skeleton, const std::string& source,
                                      const SkeletonCameraFitOptions& options = {});

// A skeleton joint in the OpenCV camera frame (x right, y down) of a fit: the file's frame has y
// up, and x mirrored when fit.mirror_x.
Eigen::Vector3d SkeletonToCamera(const Eigen::Vector3d& position_in_file, bool mirror_x);

}  // namespace bodies
