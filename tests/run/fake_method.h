#pragma once

// A method whose answer is known: disparity = `base` + x / 10 px, confidence = x / width (none
// where it stands for SGBM); it records the ratio and search limit each call carried, and throws
// on a sample named "bad"; it counts the L-shaped samples it saw.

#include <mutex>
#include <vector>

#include "core/error.h"
#include "infer/disparity_method.h"

namespace tristereo::testing {

class FakeMethod : public DisparityMethod {
 public:
  explicit FakeMethod(bool confidence = true, float base = 10)
      : DisparityMethod(confidence ? MethodKind::kTriSgm : MethodKind::kSgbm, "fake", "fake method",
                        64),
        base_(base) {}

  cv::Mat predict(const Sample& sample, PredictTimes*, cv::Mat* confidence) override {
    if (sample.id == "bad") throw Error("bad: this sample fails");
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      ratios.push_back(sample.rig_ratio);
      limits.push_back(sample.search_limit);
      if (sample.l_shaped()) ++l_shaped;
    }
    cv::Mat d(sample.left.size(), CV_32F), c(sample.left.size(), CV_32F);
    for (int x = 0; x < d.cols; ++x) {
      d.col(x).setTo(base_ + x / 10.0f);
      c.col(x).setTo(static_cast<float>(x) / static_cast<float>(d.cols));
    }
    if (confidence && has_confidence()) *confidence = c;
    return d;
  }

  std::vector<double> ratios;
  std::vector<int> limits;
  int l_shaped = 0;  // samples with a Top view

 private:
  float base_;
  std::mutex mutex_;
};

// A sample of `id` whose three views are `cols` x `rows` grey.
inline Sample grey_sample(const std::string& id, int cols = 40, int rows = 8) {
  Sample s;
  s.id = id;
  s.left = cv::Mat(rows, cols, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5));
  s.middle = s.left.clone();
  s.right = s.left.clone();
  return s;
}

}  // namespace tristereo::testing
