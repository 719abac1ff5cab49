#include "capture/depth_source.h"

#include <filesystem>

#include "capture/freenect_source.h"
#include "capture/openni2_source.h"
#include "core/error.h"

namespace bodies {

std::unique_ptr<DepthSource> OpenDepthSource(const std::string& device) {
  if (device == "kinect") return OpenFreenectSource();
  if (device == "openni2") return OpenOpenNI2Source("");
  if (device.size() > 4 && device.compare(device.size() - 4, 4, ".oni") == 0) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(device, ec)) ThrowInputError(device, "no such file");
    return OpenOpenNI2Source(device);
  }
  ThrowInputError("--device " + device, "expected 'kinect', 'openni2' or an .oni file");
}

}  // namespace bodies
