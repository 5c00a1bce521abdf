#pragma once

// The learned veto of tri-sgm's pixels: a small perceptron on each pixel tri-sgm keeps, fed with
// tri-sgm's and the network's disparities and confidences and the Left view's texture around it,
// gives the probability that tri-sgm's value is wrong (by more than 3 px); above the model's
// threshold the pixel becomes a hole, which the background fill closes. It replaces the hand
// veto (MatcherAgreement::veto_difference) for triples: on the validation triples, EPE / D1 %
// 0.930 / 3.54 with the hand veto, 0.868 / 3.24 with the bundled model; on pairs it was no better
// than the hand rule (docs/training.md, "A learned veto"), and stereo pairs take a model of
// tri-sgm's own seven inputs beside the rule instead (MatcherAgreement::pair_veto_model).
// scripts/train_veto.py trains both.

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace tristereo {

// The features, in the model's input order; a model file names those it reads: all of them, or
// some in this order (the first seven are tri-sgm's own evidence, the last five the network's).
inline constexpr const char* kVetoFeatures[] = {
    "matcher_confidence",        // tri-sgm's
    "matcher",                   // tri-sgm's disparity / 128
    "dropped_minus_matcher",     // (the value the pixel would take as a hole - tri-sgm's) / 16
    "texture",                   // 10 x the 5 x 5 mean of |dI/dx| + |dI/dy| of the grey Left view
    "kept_share",                // the share of tri-sgm's kept pixels in the 9 x 9 window
    "matcher_spread",            // the deviation of tri-sgm's kept values in the 5 x 5 window / 8
    "local_mean_minus_matcher",  // (their mean - tri-sgm's) / 8
    "network_confidence",        // the network's
    "network",                   // the network's disparity / 128
    "network_minus_matcher",     // (the network's - tri-sgm's) / 16
    "network_matcher_distance",  // |the network's - tri-sgm's| / 16
    "network_minus_dropped",     // (the network's - the value as a hole) / 16
};
inline constexpr int kVetoFeatureCount = sizeof(kVetoFeatures) / sizeof(kVetoFeatures[0]);

struct VetoModel {
  // Fully connected layers, ReLU between them, a logistic output: weight out x in, bias 1 x out
  // (CV_32FC1); the first takes one input per entry of `inputs`, the last gives one.
  struct Layer {
    cv::Mat weight, bias;
  };
  std::vector<Layer> layers;
  double threshold = 0.5;  // in (0, 1): a pixel whose probability exceeds it is vetoed
  // The indices in kVetoFeatures of the features it reads, increasing; empty: all of them.
  std::vector<int> inputs;
  int input_count() const {
    return inputs.empty() ? kVetoFeatureCount : static_cast<int>(inputs.size());
  }
};

// A model file (JSON: format "tristereo-veto-mlp", version 1, features, threshold, layers of
// weight and bias) from `text`; throws Error naming `path` and the field that is wrong.
VetoModel parse_veto_model(const std::string& text, const std::string& path);
// The same from the file; throws Error naming it where it cannot be read.
std::shared_ptr<const VetoModel> read_veto_model(const std::string& path);
// What --matcher-veto-model names: none (nullptr: the hand veto), bundled
// (bundled_veto_model_path()) or a file.
std::shared_ptr<const VetoModel> named_veto_model(const std::string& name);
// What --matcher-pair-veto-model names: none (nullptr: the hand veto alone), bundled
// (bundled_pair_veto_model_path()) or a file.
std::shared_ptr<const VetoModel> named_pair_veto_model(const std::string& name);
// The command line's, Python's and the ROS node's defaults: the bundled model for triples, the
// rule alone for pairs (the pairs' model gained on the Middlebury validation pairs and lost on
// rendered street scenes and KITTI: docs/training.md, "A learned veto").
inline constexpr const char* kDefaultVetoModel = "bundled";
inline constexpr const char* kDefaultPairVetoModel = "none";

// The features of every pixel, row by row (rows x cols by kVetoFeatureCount, CV_32FC1), from the
// Left view (CV_32FC3 in [0, 1]), tri-sgm's disparity (holes <= 0) and confidence and the
// network's disparity and confidence (CV_32FC1, wide-scale px, all of one size).
cv::Mat veto_features(const cv::Mat& left, const cv::Mat& matcher,
                      const cv::Mat& matcher_confidence, const cv::Mat& network,
                      const cv::Mat& network_confidence);

// The model's probability for each row of `features` (all kVetoFeatureCount of them; a column,
// CV_32FC1).
cv::Mat veto_probability(const VetoModel& model, const cv::Mat& features);

// The pixels the model vetoes among those tri-sgm keeps (CV_8UC1, 255 where vetoed).
cv::Mat learned_vetoed(const VetoModel& model, const cv::Mat& left, const cv::Mat& matcher,
                       const cv::Mat& matcher_confidence, const cv::Mat& network,
                       const cv::Mat& network_confidence);
// `matcher` with the pixels the model vetoes set to 0, holes like its own.
cv::Mat without_learned_vetoed(const VetoModel& model, const cv::Mat& left, const cv::Mat& matcher,
                               const cv::Mat& matcher_confidence, const cv::Mat& network,
                               const cv::Mat& network_confidence);

}  // namespace tristereo
