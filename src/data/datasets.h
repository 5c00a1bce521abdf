#pragma once

// The dataset layouts of docs/design.md §4, read from list files as the official TriStereoNet
// splits are written (paths relative to a data root).

#include <memory>
#include <string>
#include <vector>

#include "core/rig.h"
#include "data/image_io.h"
#include "data/sample.h"

namespace tristereo {

class Dataset {
 public:
  virtual ~Dataset() = default;
  virtual size_t size() const = 0;
  // Reads sample i in full (no crop); throws Error naming the file and list line.
  virtual Sample get(size_t index) const = 0;
  // The official loaders' test view of a sample (CARLA: bottom-right 512 x 960; others whole).
  virtual Sample test_view(size_t index) const { return get(index); }
  virtual std::string kind() const = 0;
};

// Which of a 2005/2006 set's seven views (view0..view6) are the Left, Middle and Right images.
// The ground truth, disp1, is view1's: Left is view1 and 1 < middle < right <= 6.
struct MiddleburyViews {
  int left = 1, middle = 3, right = 5;
  bool operator==(const MiddleburyViews& o) const {
    return left == o.left && middle == o.middle && right == o.right;
  }
};

// "1,2,5" -> {1, 2, 5}; an Error naming the value and what is expected otherwise.
MiddleburyViews parse_middlebury_views(const std::string& text);
// The rig's baseline ratio b_LR / b_LM: the views are equally spaced (1,3,5: 2; 1,2,5: 4).
double middlebury_views_ratio(const MiddleburyViews& views);

struct DatasetOptions {
  std::string kind;  // carla | eisats | kitti | middlebury | middlebury_views | folder | frames
  std::string root;
  std::string list;  // list file (carla, eisats, kitti; optional for middlebury)
  // middlebury, middlebury_views: set folders relative to root (in place of a list file).
  std::vector<std::string> sets;
  // middlebury_views: "supervised", "self_supervised" or "all" triples (middlebury_views.h).
  std::string triples = "supervised";
  // middlebury: divisor of the stored 8-bit disparity, giving wide-scale pixels (half-size
  // 2005 sets: 2); ignored for the Tsukuba layout, whose divisor is 8.
  double middlebury_scale = 2.0;
  // middlebury: the 2005/2006 views taken as Left, Middle and Right (view1 with two to its
  // right, whose spacing gives the ratio: middlebury_views_ratio).
  MiddleburyViews middlebury_views;
  // folder: a file-name pattern with "{view}" and optional "*", and the three view tokens.
  std::string pattern = "*_{view}.png";
  std::vector<std::string> view_tokens = {"left", "middle", "right"};
};

// One sample's views read from their files: a triple, or (`middle` empty) a stereo pair; views of
// different sizes are an Error naming both files.
Sample read_views(const std::string& id, const std::string& left, const std::string& middle,
                  const std::string& right, PixelScaling scaling = PixelScaling::kFullRange);
// An L-shaped rig's views (Top above Left, Right on its row); the same errors.
Sample read_l_shaped_views(const std::string& id, const std::string& left, const std::string& top,
                           const std::string& right,
                           PixelScaling scaling = PixelScaling::kFullRange);

// A rig of K views' sample: Left and each of `views`, the images of rig.views in its order, of
// Left's size; each matched on its axis at its share of the disparity (its offset over
// baseline_lr). Throws Error naming the count where it is not the rig's.
Sample read_rig_views(const std::string& id, const std::string& left,
                      const std::vector<std::string>& views, const RigGeometry& rig,
                      PixelScaling scaling = PixelScaling::kFullRange);

// Builds the dataset `options.kind` names; throws Error listing the kinds otherwise.
std::unique_ptr<Dataset> make_dataset(const DatasetOptions& options);

// The CARLA trinocular layout: "Left/.. Middle/.. Right/.. [Disparity/..]".
std::unique_ptr<Dataset> make_carla_dataset(const std::string& root, const std::string& list);
// EISATS: "..._c0.pgm ..._c1.pgm ..._c2.pgm", 10-bit grey, min-max normalised to 8 bit.
std::unique_ptr<Dataset> make_eisats_dataset(const std::string& root, const std::string& list);
// KITTI 2015: "image_2/.. image_3/.. [disp_occ_0/..]", binocular.
std::unique_ptr<Dataset> make_kitti_dataset(const std::string& root, const std::string& list);
// Middlebury sets under `root` (each a folder): 2005/2006 (`views`, by default view1/view3/view5,
// with disp1 scaled to the Left-Right pair) or the 2001 Tsukuba layout (its one triple:
// other views are an Error naming the set). `list`: one set folder per line; `sets` the same as a
// vector; both empty: every set folder under root.
std::unique_ptr<Dataset> make_middlebury_dataset(const std::string& root, const std::string& list,
                                                 double scale,
                                                 const std::vector<std::string>& sets = {},
                                                 const MiddleburyViews& views = {});
// Every triple in `root` whose names match `pattern` with the view tokens substituted.
std::unique_ptr<Dataset> make_folder_dataset(const std::string& root, const std::string& pattern,
                                             const std::vector<std::string>& view_tokens);

// A camera rig's recorded frames: root/left/, root/middle/ and root/right/ holding one image per
// frame under the same file name (a stereo pair: no middle/; an L-shaped rig: top/ in middle/'s
// place), in file-name order; no ground truth. A name in left/ missing from another view's folder
// is an error naming both.
std::unique_ptr<Dataset> make_frames_dataset(const std::string& root);

}  // namespace tristereo
