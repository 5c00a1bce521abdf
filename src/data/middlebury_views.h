#pragma once

// Training triples from Middlebury multi-view sets (the 2005/2006 layout: seven equally spaced
// views view0..view6, disp1.png = view1 -> view5, disp5.png = view5 -> view1). Every equally
// spaced (i, i+s, i+2s) is a ratio-2 triple; ground truth exists where L is view1 or view5, and
// view5 becomes a left reference by mirroring all three views and its map horizontally.

#include <memory>
#include <string>
#include <vector>

#include "data/datasets.h"

namespace tristereo {

enum class MiddleburyTriples {
  kSupervised,      // (1,3,5) and (1,2,3) with disp1; mirrored (5,3,1) and (5,4,3) with disp5
  kSelfSupervised,  // every (i, i+s, i+2s), s = 1..3, and its mirror, without ground truth
  kAll,             // the self-supervised list, with ground truth on the supervised four
};

// "supervised" | "self_supervised" | "all"; throws Error naming the value otherwise.
MiddleburyTriples parse_middlebury_triples(const std::string& name);

// `root`: the folder the set names are relative to; `sets`: the set folders ("middlebury2006/
// Baby2"), none = every set folder under root. `scale`: divisor of the stored 8-bit disp1/disp5
// giving view1 -> view5 pixels (half size: 2). Decoded views are kept in memory (a set is read
// once per process). Throws Error naming the folder or file that is missing.
std::unique_ptr<Dataset> make_middlebury_views_dataset(const std::string& root,
                                                       const std::vector<std::string>& sets,
                                                       MiddleburyTriples triples, double scale);

// The set folder names under `root` in sorted order (Middlebury layouts only).
std::vector<std::string> list_middlebury_sets(const std::string& root);

}  // namespace tristereo
