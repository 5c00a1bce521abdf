#include "data/batch.h"

#include "core/error.h"

namespace tristereo {

torch::Tensor image_to_tensor(const cv::Mat& image) {
  cv::Mat continuous = image.isContinuous() ? image : image.clone();
  if (continuous.type() != CV_32FC3) throw Error("image_to_tensor: expected a CV_32FC3 image");
  return torch::from_blob(continuous.data, {continuous.rows, continuous.cols, 3}, torch::kFloat32)
      .permute({2, 0, 1})
      .clone();
}

torch::Tensor map_to_tensor(const cv::Mat& map) {
  if (map.type() != CV_32FC1 && map.type() != CV_8UC1) {
    throw Error("map_to_tensor: expected a CV_32FC1 or CV_8UC1 map");
  }
  const cv::Mat continuous = map.isContinuous() ? map : map.clone();
  return torch::from_blob(continuous.data, {continuous.rows, continuous.cols},
                          map.type() == CV_32FC1 ? torch::kFloat32 : torch::kUInt8)
      .clone();
}

cv::Mat tensor_to_mat(const torch::Tensor& map) {
  const torch::Tensor t = map.detach().to(torch::kFloat32).contiguous().cpu();
  if (t.dim() != 2) throw Error("tensor_to_mat: expected an H x W tensor");
  return cv::Mat(static_cast<int>(t.size(0)), static_cast<int>(t.size(1)), CV_32F,
                 const_cast<float*>(t.data_ptr<float>()))
      .clone();
}

Batch make_batch(const std::vector<Sample>& samples) {
  if (samples.empty()) throw Error("make_batch: no samples");
  std::vector<torch::Tensor> l, m, r, d, v, h;
  const bool gt = samples.front().has_ground_truth();
  const bool hints = !samples.front().hints.empty();
  for (const Sample& s : samples) {
    if (s.size() != samples.front().size()) {
      throw Error("make_batch: samples '" + samples.front().id + "' and '" + s.id +
                  "' differ in size; crop them to one size");
    }
    if (s.has_ground_truth() != gt) throw Error("make_batch: ground truth in some samples only");
    if (s.hints.empty() == hints) throw Error("make_batch: hints in some samples only");
    if (s.l_shaped() != samples.front().l_shaped()) {
      throw Error("make_batch: samples '" + samples.front().id + "' and '" + s.id +
                  "' come from rigs of two layouts");
    }
    l.push_back(image_to_tensor(s.left));
    // The second pair's view: Middle, or an L-shaped rig's Top.
    m.push_back(image_to_tensor(s.l_shaped() ? s.top : s.middle));
    r.push_back(image_to_tensor(s.right));
    if (gt) {
      d.push_back(map_to_tensor(s.disparity.value));
      v.push_back(map_to_tensor(s.disparity.valid).to(torch::kBool));
    }
    if (hints) h.push_back(map_to_tensor(s.hints));
  }
  Batch b{
      torch::stack(l), torch::stack(m), torch::stack(r), samples.front().l_shaped(), {}, {}, {}};
  if (gt) {
    b.disparity = torch::stack(d);
    b.valid = torch::stack(v);
  }
  if (hints) b.hints = torch::stack(h);
  return b;
}

}  // namespace tristereo
