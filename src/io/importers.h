#pragma once

// Recordings of other tools turned into bodies-seq/1 folders (DESIGN.md, "On-disk sequence
// format"), written atomically: the output folder appears whole or not at all.
//
// Formats of the source:
//  - tum: a TUM RGB-D folder: depth.txt and rgb.txt list "timestamp filename" (# comments);
//    depth PNGs hold 5000 units per metre; each depth frame is paired with the rgb frame nearest
//    in time within max_rgb_offset_s, and a depth frame without one is dropped; fps from the
//    median step between depth timestamps; intrinsics default to ROS's 525, 525, 319.5, 239.5,
//    which the TUM benchmark's pages give for its registered frames.
//  - png: a folder of 16-bit depth PNGs (sorted by name), optionally a folder of 8-bit colour
//    PNGs or JPGs paired in sorted order; millimetres unless told.
//  - raw: a folder of (or one) headerless 640x480 uint16 little-endian depth dumps in mm
//    (libfreenect), read with io/realdepth.h ReadRawDepth16.
//  - pcd: one organized PCD file or a folder of them (io/pcd.h): z becomes depth in mm, NaN 0,
//    rgb / rgba the colour frames; intrinsics fitted to the first cloud's points.
// A skeleton file (io/skeleton_files.h) becomes landmarks.json, its mirroring and side labels
// detected on the depth. Without intrinsics, png and raw use the Kinect v1 focal length of
// core/camera.h with the image centre, except with an msr20 skeleton, whose camera (and depth
// scale, unless given) FitCameraToSkeleton fits. What was given, estimated and detected is
// recorded under "import" in sequence.json (which SequenceReader ignores).

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "io/pcd.h"
#include "io/sequence.h"
#include "io/skeleton_files.h"

namespace bodies {

enum class ImportFormat { kTum, kPng, kRaw, kPcd };

// "tum", "png", "raw" or "pcd"; InputError naming `source` otherwise.
ImportFormat ParseImportFormat(const std::string& name, const std::string& source);
const char* ImportFormatName(ImportFormat format);

// "fx,fy,cx,cy" (four finite numbers, fx, fy > 0); InputError naming `source` otherwise.
std::array<double, 4> ParseIntrinsics(const std::string& text, const std::string& source);

struct ImportOptions {
  ImportFormat format = ImportFormat::kPng;
  std::string source;      // a folder; for raw and pcd also one file
  std::string rgb_folder;  // png only: colour frames paired with the depth in sorted order
  std::optional<std::array<double, 4>> intrinsics;  // fx, fy, cx, cy in pixels
  std::optional<double> depth_scale;                // metres per depth unit
  std::optional<double> fps;
  std::string skeleton;  // empty: no landmarks
  SkeletonFormat skeleton_format = SkeletonFormat::kMsr20;
  // TUM's associate.py default: frames 20 ms apart are the same instant at 30 Hz.
  double max_rgb_offset_s = 0.02;
  SkeletonConventionOptions convention;
  void Check() const;  // InputError for non-positive scale, fps or offset, or --rgb off png
};

struct ImportSummary {
  SequenceInfo info;            // as written
  int source_frames = 0;        // depth frames found in the source
  int dropped_frames = 0;       // tum: depth frames without an rgb partner
  std::string intrinsics_from;  // "given", "estimated", "fitted to the skeleton" or "default"
  std::optional<CloudIntrinsics> estimated;       // pcd without --intrinsics
  std::optional<SkeletonCameraFit> skeleton_fit;  // msr20 without --intrinsics
  std::optional<SkeletonConvention> convention;   // with a skeleton
  int skeleton_frames = 0;
  std::vector<std::string> warnings;  // one line each, for stderr
};

// Reads the source and writes the sequence into `out_folder` (replacing only a previous sequence,
// core/atomic_file.h StagedFolder). InputError naming the file (and line) for a missing or
// unreadable file, a list line or skeleton line that is malformed, an image that is not 16-bit
// depth or 8-bit colour or differs in size from the first frame; nothing is written then.
// progress, when set, is called with (frames written, frames) after each frame.
ImportSummary ImportSequence(const ImportOptions& options, const std::string& out_folder,
                             const std::function<void(int done, int frames)>& progress = {});

}  // namespace bodies
