#pragma once

// landmarks.json of a bodies-seq/1 folder (DESIGN.md): per-frame 3D positions of named skeleton
// joints in the camera frame (metres), as a skeleton tracker (NiTE, or the simulated one) gives
// them.
//
//   {"joints": ["head", ...],
//    "frames": [{"index": 0, "positions": [[x, y, z] | null, ...], "confidence": [0..1, ...]}]}

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace bodies {

struct LandmarksFrame {
  int index = 0;  // frame number in the sequence
  // One entry per joint of LandmarksFile::joints; empty when the tracker lost that joint.
  std::vector<std::optional<Eigen::Vector3d>> positions;
  std::vector<double> confidence;  // per joint, in [0, 1]; 0 for a lost joint
};

// A frame entry ReadLandmarksFile skipped: that frame is tracked without landmarks.
struct SkippedLandmarksFrame {
  int index = -1;       // the entry's frame index, -1 when the entry has no readable index
  std::string problem;  // the InputError message: the file, the entry and what is wrong
};

struct LandmarksFile {
  std::vector<std::string> joints;
  std::vector<LandmarksFrame> frames;          // ascending, unique indices
  std::vector<SkippedLandmarksFrame> skipped;  // malformed entries (read only, never written)

  int FindJoint(const std::string& name) const;  // -1 when absent
  // The frame with this sequence index, or null when the tracker reported nothing for it.
  const LandmarksFrame* FindFrame(int index) const;
};

// Throws InputError naming `path` for a missing file, bad JSON, or a missing "joints" or
// "frames" array. A malformed frame entry (its position or confidence count differs from the
// joint count, a non-numeric, non-finite or out-of-range value, an index that is negative or not
// strictly ascending) is skipped and listed in `skipped` (a long recording survives a bad entry:
// io/frame_loss.h); more than kMaxUnreadableFramePercent of the entries malformed throws the
// first entry's error.
LandmarksFile ReadLandmarksFile(const std::string& path);

// Writes atomically (WriteFileAtomically). Throws InputError for the same inconsistencies that
// ReadLandmarksFile rejects, so that what is written can always be read back.
void WriteLandmarksFile(const std::string& path, const LandmarksFile& landmarks);

}  // namespace bodies
