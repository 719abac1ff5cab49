#pragma once

// An OpenNI2 camera (Asus Xtion, a Kinect v1 through OpenNI2's PS1080 driver) or an .oni
// recording, through libopenni2 (built only when CMake finds it: BODIES_HAVE_OPENNI2). Depth
// in PIXEL_FORMAT_DEPTH_1_MM at 640x480 (the stream's own mode when it has no such mode, as an
// .oni file keeps its recorded one); intrinsics from the stream's fields of view, the principal
// point at the image centre. A file plays once, at its recorded pace; its last frame ends the
// stream.

#include <memory>
#include <string>

#include "capture/depth_source.h"

namespace bodies {

// Whether the program was built with OpenNI2.
bool OpenNI2Available();

// `uri` empty: the first device; else an .oni file. InputError, one line, when it cannot be
// opened, has no depth stream, or the program was built without OpenNI2.
std::unique_ptr<DepthSource> OpenOpenNI2Source(const std::string& uri);

}  // namespace bodies
