#pragma once

// The smallest and largest known disparity in each pixel's square window: the span that tells
// tri-sgm's median where a depth edge is, and the key range that bounds the exact weighted
// median's search. One erosion and one dilation (OpenCV's vectorised ones).

#include <opencv2/core.hpp>

namespace tristereo {

struct WindowRange {
  cv::Mat low, high;  // CV_32FC1; a window with no known pixel: low = FLT_MAX, high = 0
};

// Over the (2 radius + 1)^2 window of every pixel of `disparity` (CV_32FC1), pixels <= 0 being
// unknown and left out.
WindowRange window_range(const cv::Mat& disparity, int radius);

// high - low, 0 where the window has no known pixel.
cv::Mat window_span(const cv::Mat& disparity, int radius);

}  // namespace tristereo
