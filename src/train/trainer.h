#pragma once

#include <memory>
#include <string>

#include "metrics/disparity_metrics.h"
#include "model/tristereo_net.h"
#include "train/distributed.h"
#include "train/train_config.h"

namespace tristereo {

// Where training stands: the next batch to run.
struct TrainPosition {
  int64_t round = 0, stage = 0, epoch = 0, batch = 0;
  int64_t step = 0;  // optimizer steps done in all
};

struct TrainerOptions {
  std::string resume;     // checkpoint to continue from
  int64_t max_steps = 0;  // stop (with a checkpoint) once this many steps are done; 0: never
  bool progress = true;
  DistributedConfig distributed;
  // Micro-batches per optimizer step, gradients averaged: one process reproduces N ranks.
  int accumulation = 1;
};

// Runs a TrainConfig: the iterative sequential schedule (rounds of stages of epochs), Adam with
// per-stage milestone schedules, atomic checkpoints (model, optimizer, position) every N steps
// and per stage, the best one by validation EPE, JSON-lines log and loss curves.
class Trainer {
 public:
  Trainer(TrainConfig config, TrainerOptions options);
  ~Trainer();

  // Trains from the current position to the end (or max_steps, or SIGINT/SIGTERM: then a
  // checkpoint is written at the next step boundary). Returns true when the schedule finished.
  bool run();

  TriStereoNetImpl& net() { return *net_; }
  const TrainPosition& position() const { return position_; }
  // Mean metrics of the current weights on the validation set.
  DisparityMetrics validate();

 private:
  void init_weights();
  // Validates, logs, keeps best.pt (resuming at the next epoch or the next batch).
  void validate_and_log(const std::string& stage, bool resume_next_epoch);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  TrainConfig config_;
  TrainerOptions options_;
  TriStereoNet net_{nullptr};
  TrainPosition position_;
};

// A training checkpoint: our checkpoint format (readable by --weights everywhere) plus optimizer
// state, position and the best validation EPE.
void write_training_checkpoint(const std::string& path, TriStereoNetImpl& net,
                               torch::optim::Adam& optimizer, const TrainPosition& position,
                               double best_epe);
// Loads weights, optimizer state and position; throws Error naming the file on mismatch.
void read_training_checkpoint(const std::string& path, TriStereoNetImpl& net,
                              torch::optim::Adam& optimizer, TrainPosition& position,
                              double& best_epe);

}  // namespace tristereo
