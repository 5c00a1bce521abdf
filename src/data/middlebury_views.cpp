#include "data/middlebury_views.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <mutex>

#include <opencv2/core.hpp>

#include "core/error.h"
#include "data/image_io.h"

namespace fs = std::filesystem;

namespace tristereo {

namespace {

constexpr int kViews = 7;  // view0..view6
constexpr int kMaxStep = 3;

// One triple of one set: view indices in L, M, R order, mirrored or not, the ground truth's file
// and its divisor (empty: photometric only).
struct Triple {
  std::string set_dir, id;
  int views[3];
  bool mirrored = false;
  std::string disparity;
  double disparity_divisor = 1.0;
};

// Decoded files, shared by every sample that uses them: a set's views are read once.
class FileCache {
 public:
  cv::Mat image(const std::string& path) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = images_.find(path);
    if (it == images_.end()) it = images_.emplace(path, read_image(path)).first;
    return it->second;
  }
  DisparityMap disparity(const std::string& path, double divisor) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string key = path + "|" + std::to_string(divisor);
    auto it = maps_.find(key);
    if (it == maps_.end()) {
      it = maps_.emplace(key, read_disparity(path, DisparityEncoding::kScaled, divisor)).first;
    }
    return it->second;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, cv::Mat> images_;
  std::map<std::string, DisparityMap> maps_;
};

cv::Mat mirrored(const cv::Mat& m) {
  cv::Mat out;
  cv::flip(m, out, 1);
  return out;
}

std::string view_path(const std::string& dir, int v) {
  return (fs::path(dir) / ("view" + std::to_string(v) + ".png")).string();
}

class MiddleburyViewsDataset : public Dataset {
 public:
  explicit MiddleburyViewsDataset(std::vector<Triple> triples)
      : triples_(std::move(triples)), cache_(std::make_unique<FileCache>()) {}
  size_t size() const override { return triples_.size(); }
  std::string kind() const override { return "middlebury_views"; }

  Sample get(size_t i) const override {
    if (i >= triples_.size()) {
      throw Error("middlebury_views dataset: sample " + std::to_string(i) + " of " +
                  std::to_string(triples_.size()));
    }
    const Triple& t = triples_[i];
    try {
      Sample s;
      s.id = t.id;
      cv::Mat* views[3] = {&s.left, &s.middle, &s.right};
      for (int k = 0; k < 3; ++k) {
        const std::string path = view_path(t.set_dir, t.views[k]);
        *views[k] = cache_->image(path);
        if (t.mirrored) *views[k] = mirrored(*views[k]);
        if (k > 0) check_same_size(s.left, view_path(t.set_dir, t.views[0]), *views[k], path);
      }
      if (!t.disparity.empty()) {
        s.disparity = cache_->disparity(t.disparity, t.disparity_divisor);
        check_same_size(s.left, view_path(t.set_dir, t.views[0]), s.disparity.value, t.disparity);
        if (t.mirrored) s.disparity = {mirrored(s.disparity.value), mirrored(s.disparity.valid)};
      }
      return s;
    } catch (const Error& e) {
      throw Error(t.set_dir + " (" + t.id + "): " + e.what());
    }
  }

 private:
  std::vector<Triple> triples_;
  std::unique_ptr<FileCache> cache_;
};

bool is_multiview_set(const fs::path& dir) {
  for (int v = 0; v < kViews; ++v) {
    if (!fs::exists(dir / ("view" + std::to_string(v) + ".png"))) return false;
  }
  return true;
}

std::string triple_id(const std::string& set, const int (&v)[3], bool mirrored) {
  return set + "/v" + std::to_string(v[0]) + std::to_string(v[1]) + std::to_string(v[2]) +
         (mirrored ? "m" : "");
}

void add_set_triples(const std::string& dir, const std::string& name, MiddleburyTriples kind,
                     double scale, std::vector<Triple>& out) {
  auto add = [&](int l, int m, int r, bool mirror, const std::string& disp, double divisor) {
    Triple t;
    t.set_dir = dir;
    t.views[0] = l;
    t.views[1] = m;
    t.views[2] = r;
    t.mirrored = mirror;
    t.id = triple_id(name, t.views, mirror);
    t.disparity = disp;
    t.disparity_divisor = divisor;
    out.push_back(t);
  };
  // disp1 / scale is view1 -> view5 (four steps): the (1,3,5) wide scale; (1,2,3) is half it.
  const std::string d1 = (fs::path(dir) / "disp1.png").string();
  const std::string d5 = (fs::path(dir) / "disp5.png").string();
  const bool has1 = fs::exists(d1), has5 = fs::exists(d5);
  if (kind == MiddleburyTriples::kSupervised) {
    if (!has1 && !has5) throw Error(dir + ": no disp1.png or disp5.png, so no supervised triples");
    if (has1) {
      add(1, 3, 5, false, d1, scale);
      add(1, 2, 3, false, d1, 2 * scale);
    }
    if (has5) {
      add(5, 3, 1, true, d5, scale);
      add(5, 4, 3, true, d5, 2 * scale);
    }
    return;
  }
  // The ground truth of a self-supervised triple, for kAll: view1's map on (1,2,3) and (1,3,5),
  // view5's on their mirrored twins.
  auto truth = [&](int l, int s, std::string& file, double& divisor) {
    if (kind != MiddleburyTriples::kAll || (s != 1 && s != 2)) return;
    if ((l == 1 && has1) || (l == 5 && has5)) {
      file = l == 1 ? d1 : d5;
      divisor = s == 2 ? scale : 2 * scale;
    }
  };
  for (int s = 1; s <= kMaxStep; ++s) {
    for (int i = 0; i + 2 * s < kViews; ++i) {
      std::string file;
      double divisor = 1.0;
      truth(i, s, file, divisor);
      add(i, i + s, i + 2 * s, false, file, divisor);
      file.clear();
      divisor = 1.0;
      truth(i + 2 * s, s, file, divisor);
      add(i + 2 * s, i + s, i, true, file, divisor);
    }
  }
}

}  // namespace

MiddleburyTriples parse_middlebury_triples(const std::string& name) {
  if (name == "supervised") return MiddleburyTriples::kSupervised;
  if (name == "self_supervised") return MiddleburyTriples::kSelfSupervised;
  if (name == "all") return MiddleburyTriples::kAll;
  throw Error("Middlebury triples '" + name + "': expected supervised, self_supervised or all");
}

std::vector<std::string> list_middlebury_sets(const std::string& root) {
  if (!fs::is_directory(root)) throw Error(root + ": no such Middlebury folder");
  std::vector<std::string> sets;
  for (const auto& entry : fs::directory_iterator(root)) {
    if (entry.is_directory() && is_multiview_set(entry.path())) {
      sets.push_back(entry.path().filename().string());
    }
  }
  std::sort(sets.begin(), sets.end());
  return sets;
}

std::unique_ptr<Dataset> make_middlebury_views_dataset(const std::string& root,
                                                       const std::vector<std::string>& sets,
                                                       MiddleburyTriples triples, double scale) {
  if (!(scale > 0)) throw Error("middlebury_views: scale must be positive");
  const std::vector<std::string> names = sets.empty() ? list_middlebury_sets(root) : sets;
  std::vector<Triple> out;
  for (const std::string& set : names) {
    const fs::path dir = fs::path(root) / set;
    if (!is_multiview_set(dir)) {
      throw Error(dir.string() + ": not a Middlebury multi-view set (expected view0.png .. view" +
                  std::to_string(kViews - 1) + ".png)");
    }
    add_set_triples(dir.string(), dir.filename().string(), triples, scale, out);
  }
  if (out.empty()) throw Error(root + ": no Middlebury multi-view sets found");
  return std::make_unique<MiddleburyViewsDataset>(std::move(out));
}

}  // namespace tristereo
