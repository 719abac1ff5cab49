#include "core/camera.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace bodies {

void PinholeCamera::Check(const char* source) const {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    ThrowInputError(source, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                                " is not usable");
  }
  if (!(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0 && std::isfinite(cx) &&
        std::isfinite(cy))) {
    ThrowInputError(source, "intrinsics must be finite with fx, fy > 0");
  }
}

}  // namespace bodies
