#pragma once

// The training checkpoint: where a run stands (TrainPosition) and the file that lets it resume
// exactly (the weights in the tool's checkpoint format, readable by --weights everywhere, with
// Adam's state by parameter name, the position and the best validation EPE).

#include <cstdint>
#include <string>

#include <torch/torch.h>

#include "io/state_dict.h"
#include "model/tristereo_net.h"
#include "train/weight_average.h"

namespace tristereo {

// Where training stands: the next batch to run.
struct TrainPosition {
  int64_t round = 0, stage = 0, epoch = 0, batch = 0;
  int64_t step = 0;  // optimizer steps done in all

  // Where a run resumes once the current batch, epoch or stage is done (checkpoints name it).
  TrainPosition after_batch() const {
    TrainPosition p = *this;
    ++p.batch;
    return p;
  }
  TrainPosition after_epoch() const {
    TrainPosition p = *this;
    ++p.epoch;
    p.batch = 0;
    return p;
  }
  TrainPosition after_stage() const {
    TrainPosition p = *this;
    ++p.stage;
    p.epoch = 0;
    p.batch = 0;
    return p;
  }
};

// A training checkpoint: our checkpoint format (readable by --weights everywhere) plus optimizer
// state, position and the best validation EPE. With an `average`, the file's weights are the
// averaged ones and the trained ones go under "training_model".
void write_training_checkpoint(const std::string& path, TriStereoNetImpl& net,
                               torch::optim::Adam& optimizer, const TrainPosition& position,
                               double best_epe, WeightAverage* average = nullptr);
// Loads weights, optimizer state and position; throws Error naming the file on mismatch. The
// network gets the trained weights ("training_model" where present); an `average` the file's.
void read_training_checkpoint(const std::string& path, TriStereoNetImpl& net,
                              torch::optim::Adam& optimizer, TrainPosition& position,
                              double& best_epe, WeightAverage* average = nullptr);

// The trained weights a training checkpoint holds (its "training_model"; a run without a weight
// average stores only those, as its "model"). A weights file of another kind gives its weights.
StateDict read_trained_weights(const std::string& path);

}  // namespace tristereo
