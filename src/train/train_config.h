#pragma once

// The training recipe (`tristereo train --config FILE.json`): model, stages, the iterative
// sequential schedule, checkpoints. See configs/ for examples; relative paths are resolved
// against the config file's folder.

#include <cstdint>
#include <string>
#include <vector>

#include "data/augment.h"
#include "data/datasets.h"
#include "data/proxy_labels.h"
#include "data/synthetic/generator.h"
#include "infer/guide_hints.h"
#include "loss/training_loss.h"
#include "model/batch_norm_statistics.h"
#include "model/precision.h"
#include "model/tristereo_net.h"
#include "train/training_hints.h"

namespace tristereo {

// A dataset as a config names it: a reader (DatasetOptions) or the synthetic generator rendering
// on the fly (kind "synthetic": count, height, width, seed, ratio, focal, family, layout,
// baseline).
struct DatasetSpec {
  DatasetOptions files;
  bool synthetic = false;
  SynthOptions synth;
  int64_t count = 0;
  // "proxy_labels": samples without ground truth are labelled by tri-sgm's confident pixels.
  bool proxy = false;
  ProxyLabelOptions proxy_labels;

  std::unique_ptr<Dataset> open() const;
  // The Middlebury set folder names this dataset reads (empty for other kinds), for the
  // held-out check.
  std::vector<std::string> set_names() const;
};

struct StageConfig {
  std::string name;
  bool supervised = true;  // "supervised" (ground truth) or "self_supervised" (photometric)
  DatasetSpec dataset;
  int epochs = 1;
  double lr = 1e-3;
  std::vector<int> milestones;  // epochs after which lr *= gamma
  double gamma = 0.5;
  int crop_height = 256, crop_width = 512;
  int batch = 1;
  int64_t max_steps_per_epoch = 0;  // 0: the whole dataset
  AugmentOptions augment;           // default: the plain random crop
  // Share of micro-batches that train the binocular deployment (M := R, ratio 1).
  double pair_share = 0;
  HintTraining hints;
  LossConfig loss;
};

enum class ValidationSelect { kMean, kTrinocular, kPair };

struct TrainConfig {
  std::string source;  // the config file, for messages
  std::string output = "runs/train";
  ModelConfig model;
  uint64_t seed = 1;
  int rounds = 1;  // K of the iterative sequential learning
  std::vector<StageConfig> stages;
  int64_t checkpoint_every = 200;  // steps; and at every stage end
  int64_t log_every = 10;
  Precision precision = Precision::kFp32;  // "precision": fp32 | bf16 | auto
  // "weight_average": the decay of an exponential moving average of the parameters, which
  // validation, best.pt and every checkpoint's weights then hold (the trained ones are kept
  // beside them for resuming); 0: off.
  double weight_average = 0;
  // Weights to start from (any --weights file); a resumed run takes its checkpoint's instead.
  std::string init;
  bool init_partial = false;  // load what matches, list the rest (e.g. GwcNet's shared parts)
  // Validation on the test view of up to `validation_samples` samples: every
  // `validation_every` steps, or after each epoch when 0.
  bool validate = false;
  DatasetSpec validation;
  int64_t validation_samples = 20;
  int64_t validation_every = 0;
  // Where the validated network's batch norms take their statistics ("batch_norm": input |
  // running), as `--batch-norm` at inference; input is what batch-1 training matches.
  BatchNormStatistics validation_batch_norm = BatchNormStatistics::kInput;
  // Also validate the binocular deployment (R fed as M, "pair": true); the best checkpoint is
  // then the one with the lowest mean of the trinocular and pair EPEs (validation_select).
  bool validation_pair = false;
  // Which validated EPE picks best.pt ("select"): the mean of all of them ("mean", the default),
  // the trinocular one alone, or the pair one alone (needs "pair": true): weights for one
  // deployment.
  ValidationSelect validation_select = ValidationSelect::kMean;
  // Factors at which the trinocular validation is repeated on resized views and ground truth
  // ("resize": [0.5]: disparities half as large, as a rig with a shorter baseline sees them);
  // each one's EPE counts in the selection score like the others.
  std::vector<double> validation_resize;
  // The hints the validated network gets ("hints": none | tri-sgm): a guided network is chosen
  // as users run it.
  HintOptions validation_hints;
  // With guided validation, also the network without hints ("unguided": true), as `--hints none`
  // runs it; its EPE counts in the selection mean like the others, so that the chosen weights
  // keep the paper's network sound (a guided run can come to lean on its hints).
  bool validation_unguided = false;
  // Middlebury set names no training stage may read (the validation sets are added to them).
  std::vector<std::string> held_out;
};

// Reads and checks a config; errors name the file and the JSON path ("stages[1].epochs").
TrainConfig read_train_config(const std::string& path);
TrainConfig parse_train_config(const std::string& json_text, const std::string& source,
                               const std::string& base_dir);

}  // namespace tristereo
