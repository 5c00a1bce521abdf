#include "classical/window_range.h"

#include <limits>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace tristereo {

WindowRange window_range(const cv::Mat& disparity, int radius) {
  if (disparity.type() != CV_32FC1) throw Error("window range: the disparity must be CV_32FC1");
  if (radius < 0) throw Error("window range: the radius must be >= 0");
  const cv::Mat unknown = disparity <= 0;
  const cv::Mat box = cv::getStructuringElement(cv::MORPH_RECT, {2 * radius + 1, 2 * radius + 1});
  WindowRange r{disparity.clone(), disparity.clone()};
  r.low.setTo(std::numeric_limits<float>::max(), unknown);
  r.high.setTo(0, unknown);
  // OpenCV's default border value leaves the extremes of the pixels inside the image.
  cv::erode(r.low, r.low, box);
  cv::dilate(r.high, r.high, box);
  return r;
}

cv::Mat window_span(const cv::Mat& disparity, int radius) {
  const WindowRange r = window_range(disparity, radius);
  cv::Mat span = r.high - r.low;
  span.setTo(0, span < 0);
  return span;
}

}  // namespace tristereo
