#pragma once

#include <memory>
#include <string>

#include "metrics/disparity_metrics.h"
#include "model/tristereo_net.h"
#include "train/distributed.h"
#include "train/train_config.h"
#include "train/training_checkpoint.h"
#include "train/weight_average.h"

namespace tristereo {

class ProgressBar;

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
  // Mean metrics of the current weights on the validation set; `pair`: R fed as M; `resize`:
  // views and ground truth resized by this factor first; `unguided`: without the validation's
  // hints.
  DisparityMetrics validate(bool pair = false, double resize = 1, bool unguided = false);

 private:
  void init_weights();
  // run -> run_stage -> run_epoch -> train_step; false: stopped (SIGINT/SIGTERM, max_steps).
  bool run_stage();
  bool run_epoch(const StageConfig& stage, const Dataset& data, int64_t steps, ProgressBar* bar);
  // An epoch (or a run stopped by --max-steps) whose disparity term saw no ground-truth pixel
  // is an Error naming the stage: its data has nothing to learn from.
  void check_supervised(const StageConfig& stage, int64_t truth_pixels, int64_t batches) const;
  // One optimizer step over `accumulation` micro-batches; returns their mean loss, `last` the
  // terms of the last micro-batch.
  double train_step(const StageConfig& stage, const Dataset& data,
                    const std::vector<int64_t>& order, uint64_t epoch_seed, LossTerms& last);
  void log_train(const StageConfig& stage, double lr, double loss, double samples_per_s,
                 const LossTerms& last);
  // Validates, logs, keeps best.pt (which resumes at `resume_at`).
  void validate_and_log(const std::string& stage, const TrainPosition& resume_at);
  // A training checkpoint in the output folder (rank 0 only) that resumes at `resume_at`.
  void save(const std::string& name, const TrainPosition& resume_at);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  TrainConfig config_;
  TrainerOptions options_;
  TriStereoNet net_{nullptr};
  TrainPosition position_;
};

}  // namespace tristereo
