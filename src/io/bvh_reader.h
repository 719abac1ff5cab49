#pragma once

// BVH motion capture (Biovision hierarchy): HIERARCHY (ROOT / JOINT / End Site, OFFSET, CHANNELS
// with X/Y/Z position and rotation in any order) and MOTION (Frames, Frame Time, one line of
// channel values per frame). Values stay in the file's units (centimetres for the clips in
// ../shared/mocap/) and degrees are converted to radians.
//
// Local transform of a joint: T(translation) * R_c1 * R_c2 * R_c3 for its rotation channels
// c1, c2, c3 in the listed order (the usual BVH convention). A position channel replaces the
// OFFSET component on its axis rather than adding to it: the Bandai clips repeat their OFFSETs in
// position channels, and the CMU clips have a zero root OFFSET, so both read right this way.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace bodies {

enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

struct BvhJoint {
  std::string name;                                  // End Sites are named "<parent>_end"
  int parent = -1;                                   // parent-first order: parent < index
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // in the parent's frame, file units
  std::vector<BvhChannel> channels;
  int first_channel = 0;  // column of channels[0] in a motion row
  bool end_site = false;
};

struct BvhClip {
  std::string source;  // the file it came from, for messages
  std::vector<BvhJoint> joints;
  int num_channels = 0;
  double frame_time_s = 0.0;
  // num_frames x num_channels, rotations already in radians.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> motion;

  int num_frames() const { return static_cast<int>(motion.rows()); }
  double fps() const { return 1.0 / frame_time_s; }
  int Find(const std::string& name) const;  // -1 when absent
  // parent_from_joint of `joint` at `frame`: its rotation and its translation.
  Eigen::Matrix3d LocalRotation(int joint, int frame) const;
  Eigen::Vector3d LocalTranslation(int joint, int frame) const;
  // World (file frame) rotations and positions of every joint at `frame` (forward kinematics).
  // Frame -1 is the zero pose: every channel 0, OFFSETs only.
  void WorldPose(int frame, std::vector<Eigen::Matrix3d>& rotations,
                 std::vector<Eigen::Vector3d>& positions) const;
};

// Throws InputError "FILE:LINE: problem" for a missing file, an unexpected or missing token,
// a non-numeric or non-finite value, a channel count or frame count that differs from the header.
BvhClip ReadBvh(const std::string& path);

}  // namespace bodies
