#include "data/proxy_labels.h"

#include <map>
#include <mutex>

#include "classical/tri_sgm.h"
#include "core/error.h"

namespace tristereo {

void ProxyLabelOptions::validate() const {
  if (!(min_confidence >= 0 && min_confidence <= 1)) {
    throw Error("proxy labels: min_confidence must lie in [0, 1], got " +
                std::to_string(min_confidence));
  }
  if (maxdisp < 2) throw Error("proxy labels: maxdisp must be at least 2");
  if (!(ratio >= 1)) throw Error("proxy labels: the ratio must be at least 1");
  if (threads < 1) throw Error("proxy labels: threads must be positive");
  try {
    matcher_options(/*binocular=*/false).validate();
  } catch (const Error& e) {
    throw Error(std::string("proxy labels: ") + e.what());
  }
}

TriSgmOptions ProxyLabelOptions::matcher_options(bool binocular) const {
  TriSgmOptions t;
  t.maxdisp = maxdisp;
  t.ratio = ratio;
  t.p1 = p1;
  t.uniqueness = uniqueness;
  t.views = binocular ? TriSgmViews::kWide : TriSgmViews::kBoth;
  t.threads = threads;
  return t;
}

DisparityMap confident_pixels(const TriSgmResult& r, double min_confidence) {
  DisparityMap m;
  m.valid = (r.disparity > 0) & (r.confidence >= min_confidence);
  m.valid /= 255;  // 1 = label, as the readers mark ground truth
  m.value = cv::Mat::zeros(r.disparity.size(), CV_32F);
  r.disparity.copyTo(m.value, m.valid);
  return m;
}

DisparityMap proxy_labels(const Sample& s, const ProxyLabelOptions& o) {
  o.validate();
  return confident_pixels(tri_sgm(s.left, s.narrow_view(), s.right, o.matcher_options(s.binocular)),
                          o.min_confidence);
}

namespace {

class ProxyLabelledDataset : public Dataset {
 public:
  ProxyLabelledDataset(std::unique_ptr<Dataset> base, const ProxyLabelOptions& o)
      : base_(std::move(base)), options_(o) {
    options_.validate();
  }
  size_t size() const override { return base_->size(); }
  std::string kind() const override { return base_->kind(); }
  Sample get(size_t i) const override { return labelled(base_->get(i), i); }
  Sample test_view(size_t i) const override { return labelled(base_->test_view(i), i + size()); }

 private:
  Sample labelled(Sample s, size_t key) const {
    if (s.has_ground_truth()) return s;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto it = labels_.find(key);
      if (it != labels_.end()) {
        s.disparity = it->second;
        return s;
      }
    }
    s.disparity = proxy_labels(s, options_);  // outside the lock: tri-sgm takes ~0.2 s
    std::lock_guard<std::mutex> lock(mutex_);
    labels_.emplace(key, s.disparity);
    return s;
  }

  std::unique_ptr<Dataset> base_;
  ProxyLabelOptions options_;
  mutable std::mutex mutex_;
  mutable std::map<size_t, DisparityMap> labels_;
};

}  // namespace

std::unique_ptr<Dataset> make_proxy_labelled_dataset(std::unique_ptr<Dataset> base,
                                                     const ProxyLabelOptions& options) {
  return std::make_unique<ProxyLabelledDataset>(std::move(base), options);
}

}  // namespace tristereo
