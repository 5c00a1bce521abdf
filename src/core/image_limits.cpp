#include "core/image_limits.h"

#include "core/error.h"

namespace tristereo {

void check_image_side(int width, int height, const std::string& what) {
  if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide) {
    throw Error(what + ": " + std::to_string(width) + "x" + std::to_string(height) +
                " pixels; each side must lie in [1, " + std::to_string(kMaxImageSide) +
                "] (OpenCV's 16-bit pixel coordinates in matching and rectification)");
  }
}

}  // namespace tristereo
