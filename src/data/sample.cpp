#include "data/sample.h"

#include <algorithm>
#include <utility>

#include "data/image_io.h"

namespace tristereo {

Sample positional_sample(std::string id, const std::vector<cv::Mat>& views,
                         const std::vector<std::string>& names, RigLayout layout) {
  CV_Assert((views.size() == 2 || views.size() == 3) && names.size() == views.size());
  Sample s;
  s.id = std::move(id);
  s.left = views.front();
  s.right = views.back();
  check_same_size(s.left, names.front(), s.right, names.back());
  if (views.size() == 2) {
    s.make_pair();
  } else {
    check_same_size(s.left, names.front(), views[1], names[1]);
    (layout == RigLayout::kLShaped ? s.top : s.middle) = views[1];
  }
  return s;
}

Sample Sample::crop(const cv::Rect& w) const {
  Sample out;
  out.id = id;
  out.binocular = binocular;
  out.rig_ratio = rig_ratio;
  out.search_limit = search_limit;
  out.left = left(w).clone();
  if (!right.empty()) out.right = right(w).clone();
  if (!middle.empty()) out.middle = binocular ? out.right : middle(w).clone();
  if (!top.empty()) out.top = top(w).clone();
  out.views = views;
  for (MatchedView& v : out.views) v.image = v.image(w).clone();
  if (!disparity.empty()) out.disparity = disparity.crop(w);
  if (!hints.empty()) out.hints = hints(w).clone();
  return out;
}

cv::Rect random_window(cv::Size image, int height, int width, std::mt19937_64& rng) {
  const int h = std::min(height, image.height), w = std::min(width, image.width);
  std::uniform_int_distribution<int> y(0, image.height - h), x(0, image.width - w);
  const int y0 = y(rng);
  return {x(rng), y0, w, h};
}

cv::Rect bottom_right_window(cv::Size image, int height, int width) {
  const int h = std::min(height, image.height), w = std::min(width, image.width);
  return {image.width - w, image.height - h, w, h};
}

}  // namespace tristereo
