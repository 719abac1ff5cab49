#pragma once

// Skeleton files of other trackers, mapped onto DESIGN.md's 15 tracker joints
// (TrackerJointNames()), and the detection of their axis and side conventions from the depth they
// came with.
//
// Formats (each reader throws InputError naming the file and line on bad input):
//  - msr20: MSR Action3D text, "x y z confidence" per line, 20 lines per frame, metres
//    (io/realdepth.h ReadMsrSkeleton; the wrist stands for our hand, the ankle for our foot).
//  - nite15: OpenNI/NiTE's 15 joints in the Cornell CAD-60 layout (the dataset's page,
//    pr.cs.cornell.edu/humanactivities/data.php, and the public CAD-60 parsers that split each
//    line into 171 comma-separated values and stop at a line "END"): per line the frame number,
//    then for each of the first 11 joints (head, neck, torso, left shoulder, left elbow, right
//    shoulder, right elbow, left hip, left knee, right hip, right knee) a 3x3 orientation, its
//    confidence, x y z in millimetres and a position confidence, then for the last 4 (left hand,
//    right hand, left foot, right foot) x y z and a confidence.
//  - kinect2: Kinect v2's 25 joints in NTU RGB+D's `.skeleton` text (read_skeleton_file.m of
//    github.com/shahroudy/NTURGB-D): the frame count, then per frame a body count and per body
//    a line of 10 values (id, clipped edges, hand states, lean, tracking state), the joint count
//    (25) and 25 lines "x y z depthX depthY colorX colorY qw qx qy qz trackingState" in metres;
//    the first body of each frame is taken, trackingState 2 / 1 / 0 gives confidence 1 / 0.5 / 0.
// Every file keeps its own axes here (y up; x possibly mirrored; "left" possibly the screen's);
// DetectSkeletonConvention finds out which, and ToLandmarks applies it.

#include <cstdint>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "io/landmarks_file.h"
#include "io/realdepth.h"

namespace bodies {

enum class SkeletonFormat { kMsr20, kNite15, kKinect2 };

// "msr20", "nite15" or "kinect2"; InputError naming `source` otherwise.
SkeletonFormat ParseSkeletonFormat(const std::string& name, const std::string& source);
const char* SkeletonFormatName(SkeletonFormat format);

// frames[f][j] is TrackerJointNames()[j] as the file labels it: metres, the file's axes.
// A joint the tracker lost has confidence 0.
struct TrackerSkeleton {
  std::vector<std::vector<SkeletonJoint>> frames;
};

TrackerSkeleton ReadTrackerSkeleton(const std::string& path, SkeletonFormat format);
TrackerSkeleton ReadNite15Skeleton(const std::string& path);
TrackerSkeleton ReadKinect2Skeleton(const std::string& path);
TrackerSkeleton TrackerSkeletonFromMsr(const SkeletonSequence& msr);

struct SkeletonConventionOptions {
  // Joints at least this confident vote (NiTE and Kinect report 0, 0.5 and 1).
  double min_confidence = 0.5;
  // A tracker's joint lies inside the body, about half a torso's depth behind the surface the
  // camera sees (SkeletonCameraFitOptions::joint_behind_surface_m uses the same 10 cm).
  double joint_behind_surface_m = 0.1;
  // A projected joint counts as on the person when the depth under it is within this of the
  // expected surface (limbs are thinner or thicker than the torso: a forearm's joint is ~3 cm
  // deep, a hip's ~12 cm; the rest is the tracker's error).
  double depth_tolerance_m = 0.25;
  void Check() const;  // InputError for a confidence outside [0, 1] or negative distances
};

// What a skeleton file's axes and labels turned out to be.
struct SkeletonConvention {
  bool mirror_x = false;    // the file's +x is the camera's -x
  bool swap_sides = false;  // the file's "left" is the person's right
  // Fraction of the confident joints projected onto valid depth near their own depth, for
  // either choice of mirror_x (how decisive the choice was).
  double on_depth_unmirrored = 0;
  double on_depth_mirrored = 0;
  int confident_joints = 0;
  // Frames whose forward direction (left shoulder - right shoulder) x up, with the chosen
  // mirror_x, points towards the camera or away from it.
  int frames_facing_camera = 0;
  int frames_facing_away = 0;
};

// Accumulates the evidence frame by frame, so that a long sequence need not be held in memory.
class SkeletonConventionDetector {
 public:
  SkeletonConventionDetector(const PinholeCamera& camera, double depth_scale,
                             const SkeletonConventionOptions& options = {});
  // `joints` in TrackerJointNames() order (a TrackerSkeleton frame) and the depth image it goes
  // with (raw units, camera-sized).
  void AddFrame(const std::vector<SkeletonJoint>& joints, const Image<std::uint16_t>& depth);
  // mirror_x: the choice with more joints on the depth (unmirrored on a tie); swap_sides: the
  // person faces away in most frames under that choice (a tracker assumes they face it).
  SkeletonConvention Result() const;

 private:
  PinholeCamera camera_;
  double depth_scale_;
  SkeletonConventionOptions options_;
  int confident_ = 0;
  int on_depth_[2] = {0, 0};  // [mirror_x]
  int facing_camera_[2] = {0, 0};
  int facing_away_[2] = {0, 0};
};

// The first `frames` frames as landmarks.json content in the camera frame (OpenCV axes, metres)
// under `convention`; a joint with confidence 0 has no position.
LandmarksFile ToLandmarks(const TrackerSkeleton& skeleton, int frames,
                          const SkeletonConvention& convention);

}  // namespace bodies
