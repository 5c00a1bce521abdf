#include "data/augment.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace tristereo {

void AugmentOptions::validate() const {
  auto fail = [](const std::string& what) { throw Error("augment: " + what); };
  if (!(scale_min > 0) || !(scale_max >= scale_min)) fail("need 0 < scale_min <= scale_max");
  for (double x : {gain, gamma, color}) {
    if (!(x >= 0 && x < 1)) fail("gain, gamma and color must be in [0, 1)");
  }
  if (!(noise >= 0 && noise < 0.5)) fail("noise must be in [0, 0.5)");
  for (double p : {blur, occlusion, blank_crops}) {
    if (!(p >= 0 && p <= 1)) fail("blur, occlusion and blank_crops are probabilities, in [0, 1]");
  }
  if (!(vertical_shift >= 0 && vertical_shift <= 8)) fail("vertical_shift must be in [0, 8] px");
}

Sample rescale(const Sample& s, double factor) {
  const cv::Size size(std::max(1, static_cast<int>(std::lround(s.size().width * factor))),
                      std::max(1, static_cast<int>(std::lround(s.size().height * factor))));
  Sample out;
  out.id = s.id;
  out.rig_ratio = s.rig_ratio;
  out.search_limit = static_cast<int>(std::ceil(s.search_limit * factor));
  const int interp = factor < 1 ? cv::INTER_AREA : cv::INTER_LINEAR;
  cv::resize(s.left, out.left, size, 0, 0, interp);
  cv::resize(s.right, out.right, size, 0, 0, interp);
  if (s.binocular) {
    out.make_pair();
  } else if (s.l_shaped()) {
    cv::resize(s.top, out.top, size, 0, 0, interp);
  } else {
    cv::resize(s.middle, out.middle, size, 0, 0, interp);
  }
  if (s.has_ground_truth()) {
    const double dx = static_cast<double>(size.width) / s.size().width;
    cv::resize(s.disparity.value, out.disparity.value, size, 0, 0, cv::INTER_NEAREST);
    cv::resize(s.disparity.valid, out.disparity.valid, size, 0, 0, cv::INTER_NEAREST);
    out.disparity.value *= dx;
  }
  return out;
}

cv::Mat blank_pixels(const Sample& sample) {
  cv::Mat grey;
  cv::cvtColor(sample.left, grey, cv::COLOR_RGB2GRAY);
  cv::Mat gx, gy, magnitude;
  // Central differences, as in a 3-tap derivative without smoothing.
  cv::Sobel(grey, gx, CV_32F, 1, 0, 1, 0.5);
  cv::Sobel(grey, gy, CV_32F, 0, 1, 1, 0.5);
  cv::magnitude(gx, gy, magnitude);
  cv::blur(magnitude, magnitude, cv::Size(9, 9), cv::Point(-1, -1), cv::BORDER_REPLICATE);
  cv::Mat blank = (magnitude < AugmentOptions::kBlankGradient) / 255;  // 0 or 1
  if (sample.has_ground_truth()) blank &= sample.disparity.valid;
  return blank;
}

cv::Rect window_with_most(const cv::Mat& mask, int count, int height, int width,
                          std::mt19937_64& rng) {
  cv::Mat sums;
  cv::integral(mask, sums, CV_32S);
  cv::Rect best;
  int most = -1;
  for (int i = 0; i < count; ++i) {
    const cv::Rect w = random_window(mask.size(), height, width, rng);
    const int n = sums.at<int>(w.y + w.height, w.x + w.width) - sums.at<int>(w.y, w.x + w.width) -
                  sums.at<int>(w.y + w.height, w.x) + sums.at<int>(w.y, w.x);
    if (n > most) {
      most = n;
      best = w;
    }
  }
  return best;
}

namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

struct Photometric {
  double gain = 1, gamma = 1, color[3] = {1, 1, 1}, noise = 0, blur_sigma = 0;
};

Photometric draw_photometric(const AugmentOptions& o, std::mt19937_64& rng) {
  Photometric p;
  if (o.gain > 0) p.gain = uniform(rng, 1 - o.gain, 1 + o.gain);
  if (o.gamma > 0) p.gamma = uniform(rng, 1 - o.gamma, 1 + o.gamma);
  if (o.color > 0) {
    for (double& c : p.color) c = uniform(rng, 1 - o.color, 1 + o.color);
  }
  if (o.noise > 0) p.noise = uniform(rng, 0, o.noise);
  if (o.blur > 0 && uniform(rng, 0, 1) < o.blur) p.blur_sigma = uniform(rng, 0.5, 1.5);
  return p;
}

// A fresh image: `view` with one photometric change applied, clamped to [0, 1].
cv::Mat apply_photometric(const cv::Mat& view, const Photometric& p, std::mt19937_64& rng) {
  cv::Mat out;
  if (p.blur_sigma > 0) {
    cv::GaussianBlur(view, out, cv::Size(0, 0), p.blur_sigma);
  } else {
    out = view.clone();
  }
  if (p.gamma != 1) cv::pow(cv::max(out, 0.0), p.gamma, out);
  out = out.mul(cv::Scalar(p.gain * p.color[0], p.gain * p.color[1], p.gain * p.color[2]));
  if (p.noise > 0) {
    cv::Mat noise(out.size(), out.type());
    cv::RNG cv_rng(rng());
    cv_rng.fill(noise, cv::RNG::NORMAL, 0.0, p.noise);
    out += noise;
  }
  return cv::min(cv::max(out, 0.0), 1.0);
}

// `view` moved right by dx and down by dy pixels (bilinear, border replicated).
cv::Mat shift_by(const cv::Mat& view, double dx, double dy) {
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::Mat out;
  cv::warpAffine(view, out, m, view.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

// A rectangle of the view's mean colour: something in front of one camera only.
void occlude(cv::Mat& view, std::mt19937_64& rng) {
  const int w = std::max(1, static_cast<int>(uniform(rng, 0.05, 0.25) * view.cols));
  const int h = std::max(1, static_cast<int>(uniform(rng, 0.05, 0.25) * view.rows));
  const int x = static_cast<int>(uniform(rng, 0, view.cols - w));
  const int y = static_cast<int>(uniform(rng, 0, view.rows - h));
  view(cv::Rect(x, y, w, h)).setTo(cv::mean(view));
}

// The training window of `s`: random, or with probability o.blank_crops the blankest of
// several (no draw is spent on the choice when blank_crops is 0).
cv::Rect training_window(const Sample& s, const AugmentOptions& o, int height, int width,
                         std::mt19937_64& rng) {
  if (o.blank_crops > 0 && uniform(rng, 0, 1) < o.blank_crops) {
    return window_with_most(blank_pixels(s), AugmentOptions::kBlankCandidates, height, width, rng);
  }
  return random_window(s.size(), height, width, rng);
}

}  // namespace

Sample training_view(const Sample& sample, const AugmentOptions& o, int height, int width,
                     std::mt19937_64& rng) {
  Sample s;
  if (o.scale_max != 1.0 || o.scale_min != 1.0) {
    // Never smaller than the crop: the window must fit.
    const double fit = std::max(static_cast<double>(height) / sample.size().height,
                                static_cast<double>(width) / sample.size().width);
    const double lo = std::max(o.scale_min, fit), hi = std::max(o.scale_max, lo);
    const double factor = std::exp(uniform(rng, std::log(lo), std::log(hi)));
    const Sample scaled = rescale(sample, factor);
    s = scaled.crop(training_window(scaled, o, height, width, rng));
  } else {
    s = sample.crop(training_window(sample, o, height, width, rng));
  }
  if (o.photometric()) {
    const Photometric shared = draw_photometric(o, rng);
    for (cv::Mat* v : {&s.left, &s.middle, &s.right, &s.top}) {
      if (v->empty() || (s.binocular && v == &s.middle)) continue;
      *v = apply_photometric(*v, o.asymmetric ? draw_photometric(o, rng) : shared, rng);
    }
    if (s.binocular) s.make_pair();
  }
  if (o.vertical_shift > 0) {
    s.right = shift_by(s.right, 0, uniform(rng, -o.vertical_shift, o.vertical_shift));
    if (s.binocular) {
      s.middle = s.right;
    } else if (s.l_shaped()) {  // across the vertical pair's epipolar lines: along rows
      s.top = shift_by(s.top, uniform(rng, -o.vertical_shift, o.vertical_shift), 0);
    } else {
      s.middle = shift_by(s.middle, 0, uniform(rng, -o.vertical_shift, o.vertical_shift));
    }
  }
  if (o.occlusion > 0 && uniform(rng, 0, 1) < o.occlusion) {
    const bool in_third = !s.binocular && uniform(rng, 0, 1) < 0.5;
    occlude(in_third ? (s.l_shaped() ? s.top : s.middle) : s.right, rng);
    if (s.binocular) s.make_pair();
  }
  return s;
}

}  // namespace tristereo
