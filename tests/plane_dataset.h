#pragma once

// An in-memory dataset of slanted planes with their ground truth (truth by construction), for
// tests of what runs over a dataset: evaluation, micro-batches.

#include <string>

#include "data/datasets.h"
#include "slanted_plane.h"

namespace tristereo::testing {

// Sample i: a plane at 6 + i + 0.02 x px on the wide scale, ratio 2, 48 x 96; with
// `truth_in_range` false its ground truth lies at 500 px (beyond any range).
class PlaneDataset : public Dataset {
 public:
  explicit PlaneDataset(size_t n, bool truth_in_range = true) : n_(n), in_range_(truth_in_range) {}
  size_t size() const override { return n_; }
  std::string kind() const override { return "planes"; }
  Sample get(size_t i) const override {
    const SlantedPlane plane(48, 96, 6.0 + static_cast<double>(i), 0.02, static_cast<int>(i) + 1);
    Sample s;
    s.id = "plane" + std::to_string(i);
    s.left = plane.view(0);
    s.middle = plane.view(0.5);
    s.right = plane.view(1);
    s.disparity.value = cv::Mat(s.left.size(), CV_32F);
    for (int x = 0; x < s.left.cols; ++x) {
      s.disparity.value.col(x).setTo(in_range_ ? plane.disparity(x) : 500.0);
    }
    s.disparity.valid = cv::Mat(s.left.size(), CV_8U, cv::Scalar(1));
    return s;
  }

 private:
  size_t n_;
  bool in_range_;
};

}  // namespace tristereo::testing
