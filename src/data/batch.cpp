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

cv::Mat tensor_to_mat(const torch::Tensor& map) {
  const torch::Tensor t = map.detach().to(torch::kFloat32).contiguous().cpu();
  if (t.dim() != 2) throw Error("tensor_to_mat: expected an H x W tensor");
  return cv::Mat(static_cast<int>(t.size(0)), static_cast<int>(t.size(1)), CV_32F,
                 const_cast<float*>(t.data_ptr<float>()))
      .clone();
}

Batch make_batch(const std::vector<Sample>& samples) {
  if (samples.empty()) throw Error("make_batch: no samples");
  std::vector<torch::Tensor> l, m, r, d, v;
  const bool gt = samples.front().has_ground_truth();
  for (const Sample& s : samples) {
    if (s.size() != samples.front().size()) {
      throw Error("make_batch: samples '" + samples.front().id + "' and '" + s.id +
                  "' differ in size; crop them to one size");
    }
    if (s.has_ground_truth() != gt) throw Error("make_batch: ground truth in some samples only");
    l.push_back(image_to_tensor(s.left));
    m.push_back(image_to_tensor(s.middle));
    r.push_back(image_to_tensor(s.right));
    if (gt) {
      const cv::Mat value = s.disparity.value.clone(), valid = s.disparity.valid.clone();
      d.push_back(torch::from_blob(value.data, {value.rows, value.cols}, torch::kFloat32).clone());
      v.push_back(
          torch::from_blob(valid.data, {valid.rows, valid.cols}, torch::kUInt8).to(torch::kBool));
    }
  }
  Batch b{torch::stack(l), torch::stack(m), torch::stack(r), {}, {}};
  if (gt) {
    b.disparity = torch::stack(d);
    b.valid = torch::stack(v);
  }
  return b;
}

}  // namespace tristereo
