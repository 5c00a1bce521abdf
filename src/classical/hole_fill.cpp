#include "classical/hole_fill.h"

#include <algorithm>

namespace tristereo {

void fill_holes_with_background(cv::Mat& disparity) {
  CV_Assert(disparity.type() == CV_32FC1);
  for (int y = 0; y < disparity.rows; ++y) {
    float* row = disparity.ptr<float>(y);
    int x = 0;
    while (x < disparity.cols) {
      if (row[x] > 0) {
        ++x;
        continue;
      }
      int end = x;  // the hole is [x, end)
      while (end < disparity.cols && !(row[end] > 0)) ++end;
      const float left = x > 0 ? row[x - 1] : 0;
      const float right = end < disparity.cols ? row[end] : 0;
      std::fill(row + x, row + end, background_between(left, right));
      x = end;
    }
  }
}

}  // namespace tristereo
