#include "data/datasets.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <sstream>

#include "core/error.h"
#include "core/rig.h"
#include "data/image_codec.h"
#include "data/image_io.h"
#include "data/list_file.h"
#include "data/middlebury_views.h"

namespace fs = std::filesystem;

namespace tristereo {

namespace {

// Paths of one sample and how to read them.
struct SampleFiles {
  std::string id;
  std::string origin;  // "list.txt:12" or the set folder, for error messages
  std::string left, middle, right, disparity;  // middle: an L-shaped rig's Top
  bool binocular = false;
  bool l_shaped = false;
  PixelScaling scaling = PixelScaling::kFullRange;
  DisparityEncoding encoding = DisparityEncoding::kAuto;
  double disparity_scale = 1.0;
};

}  // namespace

namespace {

// Left and Right, which every rig has, of one size.
Sample read_left_right(const std::string& id, const std::string& left, const std::string& right,
                       PixelScaling scaling) {
  Sample s;
  s.id = id;
  s.left = read_image(left, scaling);
  s.right = read_image(right, scaling);
  check_same_size(s.left, left, s.right, right);
  return s;
}

// A third view, of Left's size.
cv::Mat read_third_view(const Sample& s, const std::string& left, const std::string& path,
                        PixelScaling scaling) {
  cv::Mat view = read_image(path, scaling);
  check_same_size(s.left, left, view, path);
  return view;
}

}  // namespace

Sample read_views(const std::string& id, const std::string& left, const std::string& middle,
                  const std::string& right, PixelScaling scaling) {
  Sample s = read_left_right(id, left, right, scaling);
  if (middle.empty()) {
    s.make_pair();
  } else {
    s.middle = read_third_view(s, left, middle, scaling);
  }
  return s;
}

Sample read_l_shaped_views(const std::string& id, const std::string& left, const std::string& top,
                           const std::string& right, PixelScaling scaling) {
  Sample s = read_left_right(id, left, right, scaling);
  s.top = read_third_view(s, left, top, scaling);
  return s;
}

Sample read_rig_views(const std::string& id, const std::string& left,
                      const std::vector<std::string>& views, const RigGeometry& rig,
                      PixelScaling scaling) {
  if (views.size() != rig.views.size()) {
    throw Error(
        fmt::format("{} images of views for a rig of {} views beside Left: one for each, "
                    "in the rig's order",
                    views.size(), rig.views.size()));
  }
  Sample s;
  s.id = id;
  s.left = read_image(left, scaling);
  for (size_t i = 0; i < views.size(); ++i) {
    const RigView& at = rig.views[i];
    const bool vertical = at.y != 0;
    s.views.push_back({read_third_view(s, left, views[i], scaling),
                       vertical ? ViewAxis::kVertical : ViewAxis::kHorizontal,
                       (vertical ? at.y : at.x) / rig.baseline_lr});
  }
  return s;
}

namespace {

Sample load(const SampleFiles& f) {
  try {
    Sample s = f.l_shaped ? read_l_shaped_views(f.id, f.left, f.middle, f.right, f.scaling)
                          : read_views(f.id, f.left, f.binocular ? std::string() : f.middle,
                                       f.right, f.scaling);
    if (!f.disparity.empty()) {
      s.disparity = read_disparity(f.disparity, f.encoding, f.disparity_scale);
      check_same_size(s.left, f.left, s.disparity.value, f.disparity);
    }
    return s;
  } catch (const Error& e) {
    throw Error(f.origin + ": " + e.what());
  }
}

class FileDataset : public Dataset {
 public:
  FileDataset(std::string kind, std::vector<SampleFiles> files, cv::Size test_crop = {})
      : kind_(std::move(kind)), files_(std::move(files)), test_crop_(test_crop) {}
  size_t size() const override { return files_.size(); }
  Sample get(size_t i) const override {
    if (i >= files_.size()) {
      throw Error(kind_ + " dataset: sample " + std::to_string(i) + " of " +
                  std::to_string(files_.size()));
    }
    return load(files_[i]);
  }
  Sample test_view(size_t i) const override {
    Sample s = get(i);
    if (test_crop_.area() == 0) return s;
    return s.crop(bottom_right_window(s.size(), test_crop_.height, test_crop_.width));
  }
  std::string kind() const override { return kind_; }

 private:
  std::string kind_;
  std::vector<SampleFiles> files_;
  cv::Size test_crop_;
};

std::string join(const std::string& root, const std::string& rel) {
  return (fs::path(root) / rel).string();
}

std::string stem_id(const std::string& rel) { return fs::path(rel).stem().string(); }

// The files of one list line: views in list order (`views` of them: 3, or 2 for a stereo pair
// whose right image stands in for the middle), then an optional disparity.
SampleFiles list_line_files(const std::string& root, const std::string& list, const ListEntry& e,
                            size_t views) {
  SampleFiles f;
  f.id = stem_id(e.fields[0]);
  f.origin = list + ":" + std::to_string(e.line);
  f.left = join(root, e.fields[0]);
  f.right = join(root, e.fields[views - 1]);
  f.binocular = views == 2;
  if (!f.binocular) f.middle = join(root, e.fields[1]);
  if (e.fields.size() > views) f.disparity = join(root, e.fields[views]);
  return f;
}

}  // namespace

std::unique_ptr<Dataset> make_carla_dataset(const std::string& root, const std::string& list) {
  // An L-shaped rig's dataset (tristereo synth --layout l-shaped) says so in its rig.json: its
  // lines' second view is Top.
  const fs::path rig = fs::path(root) / "rig.json";
  const bool l_shaped = fs::exists(rig) && read_rig(rig.string()).layout == RigLayout::kLShaped;
  std::vector<SampleFiles> files;
  for (const ListEntry& e : read_list_file(
           list, 3, 4, l_shaped ? "Left Top Right [Disparity]" : "Left Middle Right [Disparity]")) {
    files.push_back(list_line_files(root, list, e, 3));
    files.back().l_shaped = l_shaped;
  }
  return std::make_unique<FileDataset>("carla", std::move(files), cv::Size(960, 512));
}

std::unique_ptr<Dataset> make_eisats_dataset(const std::string& root, const std::string& list) {
  std::vector<SampleFiles> files;
  for (const ListEntry& e : read_list_file(list, 3, 3, "c0 c1 c2 images")) {
    SampleFiles f = list_line_files(root, list, e, 3);
    f.scaling = PixelScaling::kMinMax;
    files.push_back(f);
  }
  return std::make_unique<FileDataset>("eisats", std::move(files));
}

std::unique_ptr<Dataset> make_kitti_dataset(const std::string& root, const std::string& list) {
  std::vector<SampleFiles> files;
  for (const ListEntry& e : read_list_file(list, 2, 3, "image_2 image_3 [disp_occ_0]")) {
    SampleFiles f = list_line_files(root, list, e, 2);
    f.encoding = DisparityEncoding::kKittiPng;
    files.push_back(f);
  }
  return std::make_unique<FileDataset>("kitti", std::move(files));
}

MiddleburyViews parse_middlebury_views(const std::string& text) {
  MiddleburyViews v;
  char c1 = 0, c2 = 0;
  std::istringstream in(text);
  in >> v.left >> c1 >> v.middle >> c2 >> v.right;
  if (!in || c1 != ',' || c2 != ',' || in.peek() != EOF || v.left != 1 || v.middle <= 1 ||
      v.right <= v.middle || v.right > 6) {
    throw Error(
        fmt::format("middlebury views '{}': expected 1,M,R with 1 < M < R <= 6 (the "
                    "ground truth is view1's; e.g. 1,3,5 or 1,2,5)",
                    text));
  }
  return v;
}

double middlebury_views_ratio(const MiddleburyViews& v) {
  return static_cast<double>(v.right - v.left) / (v.middle - v.left);
}

std::unique_ptr<Dataset> make_middlebury_dataset(const std::string& root, const std::string& list,
                                                 double scale,
                                                 const std::vector<std::string>& named_sets,
                                                 const MiddleburyViews& views) {
  if (!list.empty() && !named_sets.empty()) {
    throw Error(root + ": give the Middlebury sets as a list file or as names, not both");
  }
  std::vector<std::string> sets = named_sets;
  const bool named = !list.empty() || !named_sets.empty();
  if (!list.empty()) {
    for (const ListEntry& e : read_list_file(list, 1, 1, "set folder")) sets.push_back(e.fields[0]);
  } else if (named_sets.empty()) {
    if (!fs::is_directory(root)) throw Error(root + ": no such Middlebury folder");
    for (const auto& entry : fs::directory_iterator(root)) {
      if (entry.is_directory()) sets.push_back(entry.path().filename().string());
    }
    std::sort(sets.begin(), sets.end());
  }
  std::vector<SampleFiles> files;
  for (const std::string& set : sets) {
    const std::string dir = join(root, set);
    SampleFiles f;
    f.id = fs::path(set).filename().string();
    f.origin = dir;
    f.encoding = DisparityEncoding::kScaled;
    if (fs::exists(join(dir, "truedisp.row3.col3.pgm"))) {
      if (!(views == MiddleburyViews{})) {
        throw Error(dir +
                    ": Tsukuba has one triple (col3, col4, col5); other views are for the "
                    "2005/2006 sets");
      }
      // Tsukuba: grey = 16 x disparity to the next view; L col3, M col4, R col5.
      f.left = join(dir, "scene1.row3.col3.png");
      f.middle = join(dir, "scene1.row3.col4.png");
      f.right = join(dir, "scene1.row3.col5.png");
      f.disparity = join(dir, "truedisp.row3.col3.pgm");
      f.disparity_scale = 8.0;
    } else if (fs::exists(join(dir, "view1.png"))) {
      f.left = join(dir, fmt::format("view{}.png", views.left));
      f.middle = join(dir, fmt::format("view{}.png", views.middle));
      f.right = join(dir, fmt::format("view{}.png", views.right));
      if (fs::exists(join(dir, "disp1.png"))) f.disparity = join(dir, "disp1.png");
      // disp1 is view1 -> view5, four spacings; the Left-Right pair spans right - left.
      f.disparity_scale = scale * 4.0 / (views.right - views.left);
    } else {
      if (!named) continue;  // an unrelated folder while scanning
      throw Error(dir + ": not a Middlebury set (expected view1.png.. or the Tsukuba files)");
    }
    files.push_back(f);
  }
  if (files.empty()) throw Error(root + ": no Middlebury sets found");
  return std::make_unique<FileDataset>("middlebury", std::move(files));
}

std::unique_ptr<Dataset> make_folder_dataset(const std::string& root, const std::string& pattern,
                                             const std::vector<std::string>& tokens) {
  if (tokens.size() != 3) throw Error("folder dataset: expected three view tokens (L, M, R)");
  if (pattern.find("{view}") == std::string::npos) {
    throw Error("folder dataset: pattern '" + pattern + "' has no {view} placeholder");
  }
  if (!fs::is_directory(root)) throw Error(root + ": no such folder");
  // The pattern as a regex: '*' matches anything, "{view}" the token; the rest literally.
  auto to_regex = [&](const std::string& token) {
    std::string re;
    for (size_t i = 0; i < pattern.size(); ++i) {
      if (pattern.compare(i, 6, "{view}") == 0) {
        re += std::regex_replace(token, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)");
        i += 5;
      } else if (pattern[i] == '*') {
        re += "(.*)";
      } else if (std::string(".^$|()[]{}+?\\").find(pattern[i]) != std::string::npos) {
        re += std::string("\\") + pattern[i];
      } else {
        re += pattern[i];
      }
    }
    return std::regex(re);
  };
  const std::regex left_re = to_regex(tokens[0]);
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(root)) {
    if (entry.is_regular_file()) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  std::vector<SampleFiles> files;
  for (const std::string& name : names) {
    std::smatch m;
    if (!std::regex_match(name, m, left_re)) continue;
    // Rebuild the other views' names with the same wildcard parts.
    auto other = [&](const std::string& token) {
      std::string out;
      size_t group = 1;
      for (size_t i = 0; i < pattern.size(); ++i) {
        if (pattern.compare(i, 6, "{view}") == 0) {
          out += token;
          i += 5;
        } else if (pattern[i] == '*') {
          out += m[group++].str();
        } else {
          out += pattern[i];
        }
      }
      return out;
    };
    SampleFiles f;
    f.id = fs::path(name).stem().string();
    f.origin = join(root, name);
    f.left = join(root, name);
    f.middle = join(root, other(tokens[1]));
    f.right = join(root, other(tokens[2]));
    if (!fs::exists(f.middle) || !fs::exists(f.right)) continue;
    files.push_back(f);
  }
  if (files.empty()) {
    throw Error(root + ": no triples match '" + pattern + "' with views " + tokens[0] + ", " +
                tokens[1] + ", " + tokens[2]);
  }
  return std::make_unique<FileDataset>("folder", std::move(files));
}

std::unique_ptr<Dataset> make_frames_dataset(const std::string& root) {
  const fs::path left = fs::path(root) / "left", middle = fs::path(root) / "middle",
                 top = fs::path(root) / "top", right = fs::path(root) / "right";
  for (const fs::path& dir : {left, right}) {
    if (!fs::is_directory(dir)) {
      throw Error(dir.string() + ": no such folder (frames: " + root +
                  "/left, [middle or top,] right with one image per frame under the same name)");
    }
  }
  // An L-shaped rig's frames hold top/ (above Left) in middle/'s place.
  const bool l_shaped = fs::exists(top);
  if (l_shaped && fs::exists(middle)) {
    throw Error(root +
                ": holds middle/ and top/: an in-line rig's frames or an L-shaped rig's, "
                "not both");
  }
  const bool binocular = !l_shaped && !fs::exists(middle);
  // Frames are the images (by extension) in left/; dotfiles (an editor's, a file manager's) and
  // other files beside them are not frames.
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(left)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name[0] != '.' && is_image_file_name(name)) {
      names.push_back(name);
    }
  }
  std::sort(names.begin(), names.end());
  if (names.empty()) {
    throw Error(left.string() + ": no frames (images named *" + std::string(kImageExtensions) +
                "; dotfiles are skipped)");
  }
  std::vector<SampleFiles> files;
  for (const std::string& name : names) {
    SampleFiles f;
    f.id = fs::path(name).stem().string();
    f.origin = (left / name).string();
    f.left = (left / name).string();
    f.right = (right / name).string();
    f.middle = binocular ? f.right : ((l_shaped ? top : middle) / name).string();
    f.binocular = binocular;
    f.l_shaped = l_shaped;
    for (const std::string* other : {&f.middle, &f.right}) {
      if (!fs::is_regular_file(*other)) {
        throw Error(*other + ": missing (the frame " + f.left + " has no image of that name)");
      }
    }
    files.push_back(std::move(f));
  }
  return std::make_unique<FileDataset>("frames", std::move(files));
}

std::unique_ptr<Dataset> make_dataset(const DatasetOptions& o) {
  auto need_list = [&] {
    if (o.list.empty()) throw Error(o.kind + " dataset needs a list file (--list)");
  };
  if (o.kind == "carla") return need_list(), make_carla_dataset(o.root, o.list);
  if (o.kind == "eisats") return need_list(), make_eisats_dataset(o.root, o.list);
  if (o.kind == "kitti") return need_list(), make_kitti_dataset(o.root, o.list);
  if (o.kind == "middlebury") {
    return make_middlebury_dataset(o.root, o.list, o.middlebury_scale, o.sets, o.middlebury_views);
  }
  if (o.kind == "middlebury_views") {
    if (!o.list.empty()) throw Error("middlebury_views dataset: name the sets, not a list file");
    return make_middlebury_views_dataset(o.root, o.sets, parse_middlebury_triples(o.triples),
                                         o.middlebury_scale);
  }
  if (o.kind == "folder") return make_folder_dataset(o.root, o.pattern, o.view_tokens);
  if (o.kind == "frames") return make_frames_dataset(o.root);
  throw Error("unknown dataset '" + o.kind +
              "'; known: carla, eisats, kitti, middlebury, middlebury_views, "
              "folder, frames");
}

}  // namespace tristereo
