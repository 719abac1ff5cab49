#pragma once

// The dump folders of libfreenect's recorder (fakenect-record) that its fake device (the
// fakenect library, libfreenect-bin) plays back: INDEX.txt lists one file per line, in order;
// a file's name is TYPE-TIME-TIMESTAMP..., TYPE d (depth: "P5 640 480 65535\n" then 640x480
// little-endian 16-bit raw 11-bit values), r (RGB: a PPM) or a (accelerometer), TIME the
// recording's clock in seconds (playback sleeps out the differences).
//
// The fake device of Debian 12 (libfreenect 0.5.3) serves only FREENECT_DEPTH_11BIT, and on a
// missing or short file it exits the process (or reads past its buffer) after a line on
// stdout, so CheckFakenectDump vets a dump before the device is opened.

#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"

namespace bodies {

inline constexpr int kFakenectWidth = 640;
inline constexpr int kFakenectHeight = 480;

// The depth frames the dump at `folder` will serve (the d entries of INDEX.txt up to its first
// empty line, where fakenect stops). InputError naming the file for a missing INDEX.txt or
// listed file, a name fakenect cannot parse, or a depth or RGB file of the wrong size or
// without its one header line; and for a dump without depth frames.
int CheckFakenectDump(const std::string& folder);

// Writes a dump of raw 11-bit depth frames (kFakenectWidth x kFakenectHeight each) into
// `folder` (created), timed `fps` apart: a recording for the fake device, made without a
// Kinect (tests; a simulated sequence turned into a Kinect's raw stream).
void WriteFakenectDump(const std::string& folder, const std::vector<Image<std::uint16_t>>& raw,
                       double fps);

}  // namespace bodies
