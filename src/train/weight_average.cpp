#include "train/weight_average.h"

#include "core/error.h"

namespace tristereo {

WeightAverage::WeightAverage(TriStereoNetImpl& net, double decay)
    : params_(net.parameters()), decay_(decay) {
  if (!(decay > 0 && decay < 1)) {
    throw Error("weight average: the decay must lie in (0, 1), got " + std::to_string(decay));
  }
  average_.reserve(params_.size());
  for (const torch::Tensor& p : params_) average_.push_back(p.detach().clone());
}

void WeightAverage::update() {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < params_.size(); ++i) {
    average_[i].mul_(decay_).add_(params_[i].detach(), 1.0 - decay_);
  }
}

void WeightAverage::swap() {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < params_.size(); ++i) {
    torch::Tensor trained = params_[i].detach().clone();
    params_[i].detach().copy_(average_[i]);
    average_[i] = std::move(trained);
  }
}

void WeightAverage::reset() {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < params_.size(); ++i) average_[i].copy_(params_[i].detach());
}

}  // namespace tristereo
