#include "train/training_checkpoint.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/error.h"
#include "io/state_dict.h"
#include "io/torch_file.h"
#include "test_util.h"
#include "train/weight_average.h"

namespace tristereo {
namespace {

ModelConfig small_config(const std::string& variant = "pre_hg_ga") {
  ModelConfig c;
  c.maxdisp = 32;
  c.variant = variant;
  return c;
}

// One Adam step on random gradients, so that the optimizer has state to keep.
void one_step(TriStereoNetImpl& net, torch::optim::Adam& adam) {
  for (torch::Tensor& p : net.parameters()) p.mutable_grad() = torch::randn_like(p);
  adam.step();
}

TEST(TrainingCheckpoint, RoundTripsWeightsAdamStatePositionAndTheBestEpe) {
  torch::manual_seed(2);
  testing::TempDir dir;
  TriStereoNet net(small_config());
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-3));
  one_step(*net, adam);
  one_step(*net, adam);
  const TrainPosition at{1, 2, 3, 4, 57};
  write_training_checkpoint(dir.file("c.pt"), *net, adam, at, 1.25);

  TriStereoNet back(small_config());  // other random weights
  torch::optim::Adam adam2(back->parameters(), torch::optim::AdamOptions(1e-3));
  TrainPosition pos;
  double best = 0;
  read_training_checkpoint(dir.file("c.pt"), *back, adam2, pos, best);
  EXPECT_EQ(pos.round, 1);
  EXPECT_EQ(pos.stage, 2);
  EXPECT_EQ(pos.epoch, 3);
  EXPECT_EQ(pos.batch, 4);
  EXPECT_EQ(pos.step, 57);
  EXPECT_DOUBLE_EQ(best, 1.25);
  const auto a = net->named_parameters(), b = back->named_parameters();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(torch::equal(a[i].value(), b[i].value())) << a[i].key();
  }
  // The same next step from both: Adam's moments and step counts came back.
  torch::manual_seed(7);
  one_step(*net, adam);
  torch::manual_seed(7);
  one_step(*back, adam2);
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(torch::equal(a[i].value(), b[i].value())) << a[i].key() << " after a step";
  }
}

TEST(TrainingCheckpoint, TrainedWeightsAreTheTrainedOnesNotTheAverage) {
  torch::manual_seed(4);
  testing::TempDir dir;
  TriStereoNet net(small_config());
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-2));
  WeightAverage average(*net, 0.9);
  one_step(*net, adam);
  average.update();
  write_training_checkpoint(dir.file("c.pt"), *net, adam, TrainPosition{}, 0, &average);
  const StateDict trained = read_trained_weights(dir.file("c.pt"));
  const StateDict averaged = read_weights(dir.file("c.pt")).state;
  const auto params = net->named_parameters();  // the trained ones, outside the Scope
  int differ = 0;
  for (const auto& [key, t] : trained) {
    if (const auto* p = params.find(key)) {
      ASSERT_TRUE(torch::equal(t, *p)) << key;
      const auto a = std::find_if(averaged.begin(), averaged.end(),
                                  [&](const auto& e) { return e.first == key; });
      ASSERT_NE(a, averaged.end()) << key;
      differ += !torch::equal(t, a->second);
    }
  }
  EXPECT_GT(differ, 0);  // the average lags the step
  // A run without an average, and a plain weights file: their weights are the trained ones.
  write_training_checkpoint(dir.file("plain.pt"), *net, adam, TrainPosition{}, 0);
  write_checkpoint(dir.file("w.pt"), *net);
  for (const char* f : {"plain.pt", "w.pt"}) {
    const StateDict w = read_trained_weights(dir.file(f));
    for (const auto& [key, t] : w) {
      if (const auto* p = params.find(key)) {
        ASSERT_TRUE(torch::equal(t, *p)) << f << " " << key;
      }
    }
  }
}

TEST(TrainingCheckpoint, RefusesAnotherVariantAndAWeightsFileWithoutOptimizerState) {
  torch::manual_seed(3);
  testing::TempDir dir;
  TriStereoNet net(small_config());
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-3));
  write_training_checkpoint(dir.file("c.pt"), *net, adam, TrainPosition{}, 0);
  TriStereoNet other(small_config("cost_add"));
  torch::optim::Adam adam_other(other->parameters(), torch::optim::AdamOptions(1e-3));
  TrainPosition pos;
  double best = 0;
  try {
    read_training_checkpoint(dir.file("c.pt"), *other, adam_other, pos, best);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("variant pre_hg_ga"), std::string::npos) << e.what();
  }
  write_checkpoint(dir.file("w.pt"), *net);  // weights only, as --weights takes
  try {
    read_training_checkpoint(dir.file("w.pt"), *net, adam, pos, best);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a training checkpoint"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tristereo
