#pragma once

// `tristereo eval --report`: one self-contained HTML page (images embedded as data URIs, curves as
// inline SVG) that people compare methods on by looking: per image the Left view and each
// method's colourised disparity and error map side by side with its metrics, the worst images
// first; the summary table over images; the sparsification curves against the oracle's.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "metrics/disparity_metrics.h"
#include "metrics/sparsification.h"

namespace tristereo {

struct ReportMethodImage {
  std::string method;
  cv::Mat disparity, error;  // colourised disparity and error map (8-bit RGB)
  DisparityMetrics metrics;
};

struct ReportImage {
  std::string id;
  cv::Mat left;  // RGB, CV_32FC3 in [0, 1] or 8-bit
  std::vector<ReportMethodImage> methods;
};

struct ReportMethod {
  std::string name;
  DisparityMetrics mean;               // over images
  SparsificationCurve sparsification;  // empty fractions: the method has no confidence
};

struct ReportOptions {
  std::string title = "tristereo eval";
  int max_width = 480;  // images are shown no wider (area-resized)
};

// The page. Images are ranked by the first method's EPE, worst first.
std::string html_report(const std::vector<ReportMethod>& methods, std::vector<ReportImage> images,
                        const ReportOptions& options = {});

// An image as a data URI of its PNG (RGB in; 8-bit, or float in [0, 1]), no wider than
// `max_width`.
std::string png_data_uri(const cv::Mat& rgb, int max_width);

}  // namespace tristereo
