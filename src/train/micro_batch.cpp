#include "train/micro_batch.h"

#include <string>

#include "core/error.h"
#include "core/seed.h"
#include "data/augment.h"
#include "train/training_hints.h"

namespace tristereo {

Sample training_sample(const Dataset& data, size_t index, const StageConfig& st,
                       std::mt19937_64& rng) {
  const Sample s = data.get(index);
  if (s.size().height < st.crop_height || s.size().width < st.crop_width) {
    throw Error("stage '" + st.name + "': sample '" + s.id + "' (" +
                std::to_string(s.size().width) + "x" + std::to_string(s.size().height) +
                ") is smaller than the crop " + std::to_string(st.crop_width) + "x" +
                std::to_string(st.crop_height));
  }
  if (st.supervised && !s.has_ground_truth()) {
    throw Error("stage '" + st.name + "' is supervised but sample '" + s.id +
                "' has no ground truth (label it with \"proxy_labels\" or train it "
                "self_supervised)");
  }
  return training_view(s, st.augment, st.crop_height, st.crop_width, rng);
}

Batch micro_batch(const Dataset& data, const StageConfig& st, const ModelConfig& model,
                  const std::vector<int64_t>& order, uint64_t epoch_seed, int64_t first_slot,
                  bool& pair) {
  std::vector<Sample> samples;
  for (int k = 0; k < st.batch; ++k) {
    const int64_t slot = first_slot + k;
    std::mt19937_64 crop_rng(mix_seed(epoch_seed, static_cast<uint64_t>(slot)));
    samples.push_back(training_sample(data, static_cast<size_t>(order[slot]), st, crop_rng));
  }
  pair = false;
  if (st.pair_share > 0) {
    std::mt19937_64 rng(mix_seed(mix_seed(epoch_seed, 0x9a17), static_cast<uint64_t>(first_slot)));
    pair = std::uniform_real_distribution<double>(0, 1)(rng) < st.pair_share;
  }
  if (pair) {
    for (Sample& s : samples) s.make_pair();
  }
  if (st.hints.enabled()) {
    std::mt19937_64 rng(mix_seed(mix_seed(epoch_seed, 0x41175), static_cast<uint64_t>(first_slot)));
    const bool guided = std::uniform_real_distribution<double>(0, 1)(rng) < st.hints.share;
    for (Sample& s : samples) {
      s.hints =
          training_hints(s, st.hints, guided, model.ratio, static_cast<int>(model.maxdisp), rng);
    }
  }
  return make_batch(samples);
}

}  // namespace tristereo
