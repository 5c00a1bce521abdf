#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include <opencv2/core.hpp>

#include "classical/weighted_median.h"
#include "data/sample.h"
#include "infer/guide_hints.h"
#include "infer/matcher_agreement.h"
#include "infer/predict_times.h"
#include "infer/predictor_settings.h"
#include "model/precision.h"
#include "model/tristereo_net.h"

namespace tristereo {

// Runs a network on samples of any size: tensors in, padding and cropping by the network,
// optional bf16 autocast (oneDNN). Returns the Left view's wide-scale disparity (CV_32FC1).
// A binocular sample (the right image fed as middle) runs with ratio 1, since both "baselines"
// are then the same; triples at their rig's ratio (Sample::rig_ratio; where they name none, the
// one the network was trained for). Then, as its PredictorSettings
// say: views whose disparities use little of the network's range are upscaled (decided on
// tri-sgm's disparity where the hints or the agreement run it, before the network, which then
// runs once; else on the network's first estimate, and the network runs again)
// (the network was trained on disparities up to about its maxdisp, at a quarter of the
// resolution in its cost volume, and small images with small disparities, Tsukuba's 384 x 288
// or the validation sets resized, get a few cost-volume cells per object); the disparity is
// refined by the weighted median under the Left view; last, tri-sgm's values replace the
// network's where the two agree. The one way from a sample to a prediction: inference,
// evaluation and the trainer's validation. With its network in eval mode (as the loaders give
// it) one Predictor serves several threads at once, each sample at its own rig; a network in
// training is switched to eval and back by each call, one call at a time.
// The networks of two deployments beside a Predictor's own, each loaded by the first sample that
// needs it (once, whichever thread asks), so that triples never pay for reading them; empty: that
// deployment runs on the Predictor's network. Each must have its maxdisp (an Error at that sample
// otherwise). infer/network_loading.h (deployment_networks) makes them from weights files.
struct DeploymentNetworks {
  std::function<TriStereoNet()> pair;      // stereo pairs (binocular samples): weights for pairs
  std::function<TriStereoNet()> l_shaped;  // L-shaped rigs (a Top view): weights fine-tuned there
};

class Predictor {
 public:
  // Its settings (validated here) and networks are fixed: a Predictor of other settings is
  // another Predictor (it may share the networks).
  Predictor(TriStereoNet net, Precision precision, const PredictorSettings& settings = {},
            const DeploymentNetworks& deployments = {});

  // With `confidence`, also the network's confidence per pixel (CV_32FC1 in [0, 1]: the
  // probability mass within confidence_radius px of the sample's scale of the estimate).
  // `between_stages` (optional) runs between the stages (hints, each network run, refinement,
  // agreement) and before each of the network's layers (core/interruption.h): an exception it
  // throws ends the prediction there (Python's Ctrl-C).
  cv::Mat predict(const Sample& sample, PredictTimes* times = nullptr,
                  cv::Mat* confidence = nullptr, const std::function<void()>& between_stages = {});
  TriStereoNetImpl& net() { return *net_; }
  const TriStereoNet& network() const { return net_; }
  Precision precision() const { return precision_; }
  bool has_pair_network() const { return static_cast<bool>(pair_); }
  bool has_l_shaped_network() const { return static_cast<bool>(l_shaped_); }
  const PredictorSettings& settings() const { return settings_; }

 private:
  TriStereoNet net_;
  // A deployment's own network, loaded by the first sample that needs it.
  struct LazyNetwork {
    std::function<TriStereoNet()> load;
    std::once_flag loaded;
    TriStereoNet net{nullptr};
  };
  static std::shared_ptr<LazyNetwork> lazy(
      const std::function<TriStereoNet()>& load);  // null: none
  std::shared_ptr<LazyNetwork> pair_;              // null: pairs run on net_
  std::shared_ptr<LazyNetwork> l_shaped_;          // null: L-shaped rigs run on net_
  Precision precision_;
  PredictorSettings settings_;

  // On `sample` upscaled by `scale` (the confidence radius scaled with it), guided by `hints`
  // (at the sample's size; empty: none).
  cv::Mat run_network(const Sample& sample, double scale, const cv::Mat& hints, cv::Mat* confidence,
                      double* prepare);
  // The hints of `sample` under settings_.hints (empty: none); `matcher` receives tri-sgm's result
  // where it made them.
  cv::Mat sample_hints(const Sample& sample, TriSgmResult* matcher) const;
  // The network `sample` runs on: the pair network for a binocular sample, the L-shaped one for
  // an L-shaped sample, where there is one (loaded here the first time), net_ otherwise.
  TriStereoNetImpl& network_for(const Sample& sample);
  // A deployment's network has net_'s maxdisp, else an Error naming it (`which`).
  void check_network(const TriStereoNetImpl& other, const char* which) const;
  double upscale_factor(const cv::Mat& disparity, cv::Size size, double budget) const;
  // Refuses views below kMinSide and a first run beyond `budget` (Error naming them); returns
  // that run's estimated peak bytes.
  double check_size_and_memory(const Sample& sample, double budget) const;
  // The hints (into `hints`) and tri-sgm's result where the hints or the agreement need it, run
  // before the network (empty where neither does).
  TriSgmResult matcher_before_network(const Sample& sample, cv::Mat* hints) const;
  // The network on `sample`'s views upscaled by f, its disparity (and confidence) resized back
  // and its disparity divided by f.
  cv::Mat run_upscaled(const Sample& sample, double f, const cv::Mat& hints, cv::Mat* confidence,
                       double* prepare);
  // The baseline ratio `sample` runs at: 1 for a stereo pair (both "baselines" the same), its
  // rig's otherwise (the network's trained one where it names none).
  double ratio_of(const Sample& sample) const { return sample.ratio(net_->config().ratio); }

 public:
  static constexpr double kMinUpscale = 1.25, kMaxUpscale = 4.0, kMaxUpscaledPixels = 4e6;
  // Views smaller than this (either side, px) are refused: the hourglass's coarsest cell is 16
  // px, so below it the network sees less than one cell and returns a confident guess.
  static constexpr int kMinSide = 16;
};

}  // namespace tristereo
