#pragma once

// A depth camera as a stream of frames, whatever drives it: libfreenect (Kinect v1, and its fake
// device playing a recorded dump), OpenNI2 (Asus Xtion, Kinect v1, .oni files), or a test's own.
// `bodies capture` records one into a bodies-seq/1 sequence; `bodies fit --live` tracks it.

#include <cstdint>
#include <memory>
#include <string>

#include "core/image.h"
#include "io/sequence.h"

namespace bodies {

class DepthSource {
 public:
  virtual ~DepthSource() = default;

  // What the frames are: size, intrinsics, depth scale (metres per unit) and nominal fps, as
  // sequence.json will record them (frames and patterns are the writer's business).
  virtual const SequenceInfo& info() const = 0;
  // Where the frames come from, for messages ("Kinect v1 (libfreenect)", a dump's folder).
  virtual std::string name() const = 0;
  // Blocks until the next depth frame and writes it into `depth` (info()'s size, in depth
  // units, 0 = no measurement; the buffer is reused). False at the end of the stream (a played
  // file or dump ended); InputError naming the source when the camera fails or stops sending.
  virtual bool Next(Image<std::uint16_t>& depth) = 0;
};

// The camera a user names: "kinect" (libfreenect, the first Kinect v1; FAKENECT_PATH with the
// fakenect library plays a dump instead, see freenect_source.h), "openni2" (the first OpenNI2
// device) or a .oni file (OpenNI2 playback). InputError naming it when it cannot be opened, was
// not built in, or no such device is connected.
std::unique_ptr<DepthSource> OpenDepthSource(const std::string& device);

}  // namespace bodies
