#pragma once

// A Kinect v1 through libfreenect (Debian's libfreenect-dev). On a device, depth comes in
// FREENECT_DEPTH_MM: millimetres from the device's own calibration, in the IR camera's frame
// (KinectDepthCamera's intrinsics). libfreenect's fake device (the fakenect library of
// libfreenect-bin, first on LD_LIBRARY_PATH, FAKENECT_PATH naming a dump: fakenect_dump.h)
// serves only the raw 11-bit values, converted with KinectRawToMm; the dump is vetted first
// (CheckFakenectDump) and its end is the end of the stream.

#include <memory>

#include "capture/depth_source.h"

namespace bodies {

// Whether the program was built with libfreenect.
bool FreenectAvailable();

// The first Kinect v1 (or the fake device): InputError, one line, when none is connected, it
// cannot be opened, the dump is bad, or the program was built without libfreenect.
std::unique_ptr<DepthSource> OpenFreenectSource();

}  // namespace bodies
