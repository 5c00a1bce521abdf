#pragma once

#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "classical/tri_sgm.h"
#include "data/sample.h"

namespace tristereo {

// Where the network's guiding hints (guide_volume) come from: none (the paper's network),
// tri-sgm's confident pixels on the sample's own views, or the sample's `hints` (a sparse file:
// a LiDAR projected into the Left view, a user's own matcher). The bundled triple and pair
// weights were both trained with tri-sgm's hints (docs/training.md, runs 19 and 21).
enum class HintSource { kNone, kTriSgm, kSample };

// The command line's and the Python module's default source (the library's HintOptions keep
// none: the network as given). "auto", the default while the pair weights were trained without
// hints (tri-sgm's for a triple, none for a pair), now names tri-sgm's for both.
inline constexpr const char* kDefaultHints = "tri-sgm";

struct HintOptions {
  HintSource source = HintSource::kNone;
  // tri-sgm's pixels of at least this confidence are hints.
  double min_confidence = 0.5;

  bool enabled() const { return source != HintSource::kNone; }
  void validate() const;  // throws Error naming the bad value
};

// The source "none" | "tri-sgm" | "auto" names; nullopt for any other string (a file's path).
std::optional<HintSource> named_hint_source(const std::string& name);
// The same, anything else an error naming it (a file is the CLI's to read).
HintSource parse_hint_source(const std::string& name);
std::string hint_source_name(HintSource source);

// tri-sgm on the sample's views (both pairs of a triple at `ratio`, the wide pair of a stereo
// pair) over [0, maxdisp): its disparity where the confidence is at least `min_confidence`,
// else 0 (CV_32FC1). `full`, where given, receives tri-sgm's whole result.
cv::Mat tri_sgm_hints(const Sample& sample, double ratio, int maxdisp, double min_confidence,
                      int threads, TriSgmResult* full = nullptr);

// A sparse disparity file as hints for a Left view of `size` (read_disparity: PFM, KITTI-style
// 16-bit PNG; its invalid pixels 0). Errors name the file and both sizes where they differ.
cv::Mat read_hints(const std::string& path, cv::Size size);

// `hints` (CV_32FC1, wide-scale px, 0 = none) for views resized by `scale` to `size`: nearest
// samples, values times the scale.
cv::Mat scale_hints(const cv::Mat& hints, double scale, cv::Size size);

}  // namespace tristereo
