#pragma once

// What one training step sees: a stage's samples augmented and cropped, drawn from the epoch's
// order, a share of them as stereo pairs and a share guided by hints, each draw seeded by the
// epoch and the slot so that a resumed or data-parallel run draws the same.

#include <cstdint>
#include <random>
#include <vector>

#include "data/batch.h"
#include "data/datasets.h"
#include "model/tristereo_net.h"
#include "train/train_config.h"

namespace tristereo {

// Sample `index` as the stage trains on it: augmented and cropped; throws Error naming the stage
// and the sample where it is smaller than the crop, or a supervised stage's sample has no ground
// truth.
Sample training_sample(const Dataset& data, size_t index, const StageConfig& stage,
                       std::mt19937_64& rng);

// The micro-batch of `stage.batch` samples from `first_slot` of the epoch's `order`; `pair` tells
// whether it trains the binocular deployment (probability stage.pair_share: every sample's right
// view fed as middle).
Batch micro_batch(const Dataset& data, const StageConfig& stage, const ModelConfig& model,
                  const std::vector<int64_t>& order, uint64_t epoch_seed, int64_t first_slot,
                  bool& pair);

}  // namespace tristereo
