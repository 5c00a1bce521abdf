#pragma once

// Sparse proxy ground truth from the classical trinocular matcher: tri-sgm's confident pixels
// label real triples that have none (a rig's own recordings, the Middlebury views without
// disp1/disp5), so that supervised training can use them.

#include <memory>

#include "classical/tri_sgm.h"
#include "data/datasets.h"
#include "data/disparity_io.h"

namespace tristereo {

struct ProxyLabelOptions {
  double min_confidence = 0.5;  // keep pixels whose tri-sgm confidence is at least this
  int maxdisp = 192;            // tri-sgm's search range on the wide scale
  double ratio = 2.0;           // the rig's b_LR / b_LM (the recipe's "ratio")
  // tri-sgm's P1 and uniqueness (its defaults when not given; the bundled weights' recipes name
  // the settings their labels were made with).
  int p1 = TriSgmOptions{}.p1;
  double uniqueness = TriSgmOptions{}.uniqueness;
  int threads = 2;

  void validate() const;  // throws Error naming the bad field
  // tri-sgm's options for a sample (both pairs; the wide pair alone for a stereo pair).
  TriSgmOptions matcher_options(bool binocular) const;
};

// tri-sgm's disparity where it is valid and its confidence at least `min_confidence`, elsewhere
// 0 and invalid: its pixels to be trusted (labels, the network's hints).
DisparityMap confident_pixels(const TriSgmResult& result, double min_confidence);

// tri-sgm on the sample's views (both pairs; the wide pair alone for a stereo pair): its
// disparity where the confidence is at least `min_confidence`, elsewhere invalid.
DisparityMap proxy_labels(const Sample& sample, const ProxyLabelOptions& options);

// `base` with proxy labels on every sample without ground truth (computed on first use and
// kept; a sample is labelled once per process); samples with ground truth are left as they are.
std::unique_ptr<Dataset> make_proxy_labelled_dataset(std::unique_ptr<Dataset> base,
                                                     const ProxyLabelOptions& options);

}  // namespace tristereo
