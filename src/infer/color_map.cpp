#include "infer/color_map.h"

#include <opencv2/imgproc.hpp>

namespace tristereo {

namespace {

double valid_max(const DisparityMap& d) {
  double lo = 0, hi = 0;
  if (cv::countNonZero(d.valid) > 0) cv::minMaxLoc(d.value, &lo, &hi, nullptr, nullptr, d.valid);
  return hi > 0 ? hi : 1.0;
}

cv::Mat turbo(const cv::Mat& unit) {  // CV_8U in, RGB out
  cv::Mat bgr, rgb;
  cv::applyColorMap(unit, bgr, cv::COLORMAP_TURBO);
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

}  // namespace

cv::Mat colorize_disparity(const DisparityMap& d, double max_disparity) {
  const double top = max_disparity > 0 ? max_disparity : valid_max(d);
  cv::Mat unit;
  d.value.convertTo(unit, CV_8U, 255.0 / top);
  cv::Mat rgb = turbo(unit);
  if (!d.valid.empty()) rgb.setTo(cv::Scalar::all(0), d.valid == 0);
  return rgb;
}

cv::Mat colorize_disparity_with_legend(const DisparityMap& d, double max_disparity) {
  const double top = max_disparity > 0 ? max_disparity : valid_max(d);
  const cv::Mat image = colorize_disparity(d, top);
  const int bar_h = std::max(14, image.rows / 16), text_h = bar_h + 4;
  cv::Mat ramp(1, image.cols, CV_8U);
  for (int x = 0; x < image.cols; ++x)
    ramp.at<uint8_t>(0, x) = cv::saturate_cast<uint8_t>(255.0 * x / (image.cols - 1));
  cv::Mat bar;
  cv::resize(turbo(ramp), bar, {image.cols, bar_h}, 0, 0, cv::INTER_NEAREST);
  cv::Mat legend(bar_h + text_h, image.cols, CV_8UC3, cv::Scalar::all(255));
  bar.copyTo(legend(cv::Rect(0, 0, image.cols, bar_h)));
  const double scale = std::max(0.35, bar_h / 28.0);
  const int baseline_y = bar_h + text_h - 4;
  cv::putText(legend, "0 px (far)", {2, baseline_y}, cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar::all(0), 1, cv::LINE_AA);
  const std::string right = cv::format("%.0f px (near)", top);
  int base = 0;
  const cv::Size size = cv::getTextSize(right, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  cv::putText(legend, right, {image.cols - size.width - 2, baseline_y}, cv::FONT_HERSHEY_SIMPLEX,
              scale, cv::Scalar::all(0), 1, cv::LINE_AA);
  cv::Mat out;
  cv::vconcat(image, legend, out);
  return out;
}

cv::Mat error_map(const cv::Mat& prediction, const DisparityMap& gt) {
  // Upper bin edges of the normalised error min(|e| / 3, 20 |e| / d), and their colours.
  static const struct {
    double upper;
    uint8_t r, g, b;
  } kBins[] = {{0.0625, 49, 54, 149}, {0.125, 69, 117, 180}, {0.25, 116, 173, 209},
               {0.5, 171, 217, 233},  {1, 224, 243, 248},    {2, 254, 224, 144},
               {4, 253, 174, 97},     {8, 244, 109, 67},     {16, 215, 48, 39},
               {1e30, 165, 0, 38}};
  cv::Mat out(prediction.size(), CV_8UC3, cv::Scalar::all(0));
  for (int y = 0; y < out.rows; ++y) {
    for (int x = 0; x < out.cols; ++x) {
      if (!gt.valid.at<uint8_t>(y, x)) continue;
      const double d = gt.value.at<float>(y, x);
      const double e = std::abs(prediction.at<float>(y, x) - d);
      const double n = std::min(e / 3.0, d > 0 ? 20.0 * e / d : e / 3.0);
      for (const auto& bin : kBins) {
        if (n < bin.upper) {
          out.at<cv::Vec3b>(y, x) = {bin.r, bin.g, bin.b};
          break;
        }
      }
    }
  }
  return out;
}

}  // namespace tristereo
