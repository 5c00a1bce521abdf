#pragma once

// The largest images the tool takes: OpenCV keeps pixel coordinates in 16-bit signed integers in
// its semi-global matcher, its speckle filter and its remapping (rectification), and past 32767
// columns they wrap and corrupt its memory. Every method and the rectification refuse a larger
// side before any work.

#include <string>

namespace tristereo {

inline constexpr int kMaxImageSide = 32767;

// Throws Error naming `what` where a side of a `width` x `height` image exceeds kMaxImageSide
// (or is not positive).
void check_image_side(int width, int height, const std::string& what);

}  // namespace tristereo
