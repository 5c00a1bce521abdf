#pragma once

// Where batch norm takes its statistics at inference.
//
// A network trained with batch 1 (as the bundled weights are, on 2 cores) never used running
// statistics in training: every layer was normalised by its own input's mean and variance, and
// the running averages it carries follow the last ~10 crops of training (momentum 0.1). On the
// held-out real sets its predictions with each image's own statistics are better than with the
// running ones (docs/training.md, "Batch-norm statistics at inference").

#include <torch/torch.h>

#include <string>
#include <vector>

namespace tristereo {

enum class BatchNormStatistics {
  kRunning,  // the running averages kept in the weights (the usual inference)
  kInput,    // each input's own, as in training with batch 1
};
BatchNormStatistics parse_batch_norm_statistics(const std::string& name);  // running | input
const char* batch_norm_statistics_name(BatchNormStatistics s);

// While alive, every batch norm under `net` normalises by the statistics of its own input
// instead of its running statistics, which stay as they were (momentum 0 meanwhile); modes,
// momentum and num_batches_tracked are restored when it ends.
class InputStatisticsScope {
 public:
  explicit InputStatisticsScope(torch::nn::Module& net);
  ~InputStatisticsScope();
  InputStatisticsScope(const InputStatisticsScope&) = delete;
  InputStatisticsScope& operator=(const InputStatisticsScope&) = delete;

 private:
  struct Layer {
    torch::nn::Module* module;
    c10::optional<double>* momentum;
    c10::optional<double> previous_momentum;
    torch::Tensor num_batches_tracked, count_before;
    bool was_training;
  };
  std::vector<Layer> layers_;
};

}  // namespace tristereo
