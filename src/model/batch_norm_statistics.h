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

// While alive, every batch norm of the network's blocks (ConvBn2d, ConvBn3d, DeconvBn3d) that
// this thread runs in inference normalises by the statistics of its own input instead of the
// running ones, which are neither read nor written. The flag is the thread's own and nothing in
// the network changes, so that other threads' predictions with the same network are unaffected.
class InputStatisticsScope {
 public:
  InputStatisticsScope();
  ~InputStatisticsScope();
  InputStatisticsScope(const InputStatisticsScope&) = delete;
  InputStatisticsScope& operator=(const InputStatisticsScope&) = delete;

  static bool active();  // on this thread

 private:
  bool previous_;
};

}  // namespace tristereo
