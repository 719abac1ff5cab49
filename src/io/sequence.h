#pragma once

// The bodies-seq/1 folder format (DESIGN.md, "On-disk sequence format"):
//   sequence.json, depth/%06d.png (16-bit grey, z = value * depth_scale, 0 = no measurement),
//   rgb/%06d.png (8-bit RGB registered to depth, optional), landmarks.json (optional).
// SequenceReader streams frames into caller-owned buffers; SequenceWriter writes every file
// atomically (core/atomic_file.h).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/image.h"
#include "io/frame_loss.h"
#include "io/landmarks_file.h"

namespace bodies {

struct SequenceInfo {
  double fps = 30.0;
  PinholeCamera camera;        // width, height and intrinsics (depth and RGB share them)
  double depth_scale = 0.001;  // metres per depth unit
  std::string depth_pattern = "depth/%06d.png";  // relative to the folder, one %d (or %0Nd)
  std::string rgb_pattern;                       // empty: no RGB ("rgb": null)
  int frames = 0;
  std::string landmarks;  // empty: no landmarks file ("landmarks": null)

  bool has_rgb() const { return !rgb_pattern.empty(); }
  bool has_landmarks() const { return !landmarks.empty(); }
  // Throws InputError naming `source` for a non-positive fps, scale or frame count, bad
  // intrinsics or a pattern that is not "text%0Ndtext".
  void Check(const std::string& source) const;
};

// Parses FOLDER/sequence.json; InputError naming the file for a missing file, bad JSON, a wrong
// "format" or a missing or mistyped key.
SequenceInfo ReadSequenceInfo(const std::string& folder);

// FOLDER/pattern with the frame index substituted ("depth/%06d.png", 7 -> "depth/000007.png").
std::string FramePath(const std::string& folder, const std::string& pattern, int index);

class SequenceReader {
 public:
  // Reads sequence.json and the landmarks file (when named), and checks that the frame files
  // exist: InputError naming the first missing one when more than kMaxUnreadableFramePercent of
  // the depth (or RGB) frames are missing, so that a truncated sequence fails here, not half-way
  // through a fit. Fewer missing frames are left to ReadDepth / ReadRgb (a lost frame).
  explicit SequenceReader(const std::string& folder);

  const std::string& folder() const { return folder_; }
  const SequenceInfo& info() const { return info_; }
  int num_frames() const { return info_.frames; }
  const LandmarksFile& landmarks() const { return landmarks_; }  // empty without a file
  // How many depth / RGB frame files were missing when the reader was made.
  int missing_depth_frames() const { return missing_depth_; }
  int missing_rgb_frames() const { return missing_rgb_; }

  // Frame `index` in [0, num_frames()) into `depth` (raw units; multiply by depth_scale).
  // The output buffers are reused (no allocation once they have the frame's size; OpenCV's
  // decoder still allocates its own matrix per frame). InputError naming
  // the PNG when it is unreadable, not 16-bit single-channel, or not width x height.
  void ReadDepth(int index, Image<std::uint16_t>& depth);
  // Requires info().has_rgb(). InputError when not 8-bit colour or of the wrong size.
  void ReadRgb(int index, Image<Rgb8>& rgb);

 private:
  std::string folder_;
  SequenceInfo info_;
  LandmarksFile landmarks_;
  int missing_depth_ = 0;
  int missing_rgb_ = 0;
  std::vector<unsigned char> file_bytes_;  // reused encoded PNG
  cv::Mat decoded_;                        // the last decoded PNG
};

class SequenceWriter {
 public:
  // Checks `info`, creates FOLDER and the frame sub-folders, and writes sequence.json.
  SequenceWriter(const std::string& folder, const SequenceInfo& info);

  const SequenceInfo& info() const { return info_; }
  // The image must be info().camera.width x height (programmer error otherwise).
  void WriteDepth(int index, const Image<std::uint16_t>& depth);
  void WriteRgb(int index, const Image<Rgb8>& rgb);
  // Writes info().landmarks (which must be set).
  void WriteLandmarks(const LandmarksFile& landmarks);
  // Rewrites sequence.json with `frames` (1 <= frames <= info().frames): a writer stopped early
  // (an interrupted simulation) leaves a valid sequence of the frames it wrote.
  void Truncate(int frames);

 private:
  void WriteInfo() const;  // sequence.json from info_

  std::string folder_;
  SequenceInfo info_;
  std::vector<unsigned char> encoded_;  // reused PNG encoding buffer
  cv::Mat bgr_;                         // reused RGB -> BGR (OpenCV order) copy
};

}  // namespace bodies
