#pragma once

// The synthetic trinocular scene generator behind `tristereo synth` (and an in-process dataset
// that renders on the fly): three rectified pinhole cameras in line or L-shaped, exact ground
// truth.

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "core/rig.h"
#include "data/datasets.h"
#include "data/sample.h"

namespace tristereo {

struct SynthOptions {
  int height = 256;
  int width = 512;
  uint64_t seed = 1;
  // In line: Middle at b_LR / r on Left's row (r >= 1); L-shaped: Top at b_LR / r above Left
  // (any r > 0), no Middle.
  RigLayout layout = RigLayout::kInline;
  double ratio = 2.0;
  double baseline = 0.386;       // b_LR in metres (the paper's rig)
  double focal = 0.0;            // pixels; 0: from the horizontal field of view
  double fov_degrees = 55.0;     // gives ~190 px at 1 m for 512 columns
  int supersample = 2;           // s x s rays on object edges (1: none)
  double noise_sigma = 0.01;     // sensor noise, [0, 1] units
  bool camera_variation = true;  // per-camera gain and offset, as real rigs differ
  double split = 0.8;            // fraction of samples in train.txt
  int threads = 0;               // 0: all cores
  // Scene family: street (driving), objects (shapes in front of a wall, FlyingThings-like),
  // room (interiors), shelves (horizontal structure: shelving, railings, blinds, banded
  // surfaces, which a horizontal pair cannot match and a vertical one can), mixed (street,
  // objects or room, a third each) or all (the four, a quarter each).
  std::string family = "street";
  // A sequence: every sample is the first one's scene, seen by the same rig moved `step` metres
  // forward a frame (0: standing still, only the sensor noise changes), so that frames follow
  // each other as a drive's do.
  bool sequence = false;
  double step = 0.1;

  RigGeometry rig() const;
  void validate() const;  // throws Error naming the bad option
};

// One rendered sample: the Sample (views + ground truth; sky invalid, value 0) and the
// occlusion mask (CV_8U, 1 = the Left pixel is not visible in Middle (Top) or Right).
struct SyntheticSample {
  Sample sample;
  cv::Mat occlusion;
};

// Renders sample `index` of the dataset `options.seed` describes; deterministic in
// (options, index) whatever the thread count. `threads` parallelises over rows.
SyntheticSample render_synthetic_sample(const SynthOptions& options, int64_t index,
                                        int threads = 1);

// Writes `count` samples in the CARLA layout under `out`: Left/ Middle/ Right/ (8-bit PNG; an
// L-shaped rig's Top/ in Middle's place),
// Disparity/ (float PFM, wide scale, 0 = sky/invalid), Occlusion/ (PNG, 255 = occluded),
// train.txt, test.txt, rig.json and synth.json (the options). Shows a progress bar.
void write_synthetic_dataset(const SynthOptions& options, const std::string& out, int64_t count,
                             bool progress = true);

// A dataset of `count` samples rendered when asked for: training without disk.
std::unique_ptr<Dataset> make_synthetic_dataset(const SynthOptions& options, int64_t count);

}  // namespace tristereo
