#include "train/trainer.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/state_dict.h"
#include "io/torch_file.h"
#include "test_util.h"

namespace tristereo {
namespace {

// A recipe small enough for a test: 32 x 64 synthetic crops, maxdisp 32, two stages.
std::string tiny_config(const std::string& output, int batch = 1) {
  return R"({
    "output": ")" +
         output + R"(", "maxdisp": 32, "seed": 3, "checkpoint_every": 100,
    "log_every": 1,
    "stages": [
      {"name": "real", "kind": "self_supervised",
       "dataset": {"kind": "synthetic", "count": 8, "height": 48, "width": 80, "seed": 5},
       "epochs": 1, "lr": 0.001, "crop": [32, 64], "batch": )" +
         std::to_string(batch) + R"(,
       "max_steps_per_epoch": 2},
      {"name": "synthetic", "kind": "supervised",
       "dataset": {"kind": "synthetic", "count": 8, "height": 48, "width": 80, "seed": 6},
       "epochs": 2, "lr": 0.001, "milestones": [1], "crop": [32, 64], "batch": )" +
         std::to_string(batch) + R"(, "max_steps_per_epoch": 1}
    ]})";
}

TrainConfig config_in(const testing::TempDir& dir, const std::string& name, int batch = 1) {
  return parse_train_config(tiny_config(dir.file(name), batch), name + ".json",
                            dir.path().string());
}

// parameters_only: skip batch-norm statistics, which one process accumulating micro-batches
// updates once per micro-batch while data-parallel ranks keep rank 0's (as PyTorch DDP does).
void expect_same_weights(const std::string& a, const std::string& b, double tolerance,
                         bool parameters_only = false) {
  const WeightsFile wa = read_weights(a), wb = read_weights(b);
  ASSERT_EQ(wa.state.size(), wb.state.size());
  for (size_t i = 0; i < wa.state.size(); ++i) {
    ASSERT_EQ(wa.state[i].first, wb.state[i].first);
    const std::string& key = wa.state[i].first;
    if (parameters_only && (key.find("running_") != std::string::npos ||
                            key.find("num_batches") != std::string::npos)) {
      continue;
    }
    const double diff =
        (wa.state[i].second.to(torch::kFloat64) - wb.state[i].second.to(torch::kFloat64))
            .abs()
            .max()
            .item<double>();
    EXPECT_LE(diff, tolerance) << wa.state[i].first;
  }
}

TEST(Trainer, ResumedRunMatchesAnUninterruptedOne) {
  testing::TempDir dir;
  {
    TrainerOptions o;
    o.progress = false;
    Trainer full(config_in(dir, "full"), o);
    EXPECT_TRUE(full.run());
    EXPECT_EQ(full.position().step, 4);
  }
  {
    TrainerOptions o;
    o.progress = false;
    o.max_steps = 3;  // stops inside the second stage
    Trainer part(config_in(dir, "part"), o);
    EXPECT_FALSE(part.run());
  }
  // As a run killed after logging a step its checkpoint does not hold.
  std::ofstream(dir.file("part/log.jsonl"), std::ios::app) << "{\"type\":\"train\",\"step\":4}\n";
  std::ofstream(dir.file("part/train.tsv"), std::ios::app) << "4\t9.9\t0.001\n";
  TrainerOptions o;
  o.progress = false;
  o.resume = dir.file("part/checkpoint_last.pt");
  Trainer rest(config_in(dir, "part"), o);
  EXPECT_EQ(rest.position().step, 3);
  EXPECT_TRUE(rest.run());
  EXPECT_EQ(rest.position().step, 4);
  expect_same_weights(dir.file("full/final.pt"), dir.file("part/final.pt"), 0.0);
  // The logs and the checkpoints are where they should be; the resumed run's logs hold each
  // step once, as the uninterrupted run's.
  auto lines_of = [&](const std::string& path) {
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  };
  EXPECT_EQ(lines_of(dir.file("full/log.jsonl")).size(), 4u);
  EXPECT_EQ(lines_of(dir.file("part/log.jsonl")).size(), 4u);
  EXPECT_EQ(lines_of(dir.file("part/train.tsv")), lines_of(dir.file("full/train.tsv")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("full/round0_real.pt")));
}

TEST(Trainer, WeightAverageIsWhatCheckpointsHoldAndResumesExactly) {
  testing::TempDir dir;
  auto averaged = [&](const std::string& name) {
    std::string text = tiny_config(dir.file(name));
    const std::string key = "\"log_every\": 1,";
    text.replace(text.find(key), key.size(), key + " \"weight_average\": 0.5,");
    return parse_train_config(text, name + ".json", dir.path().string());
  };
  {
    TrainerOptions o;
    o.progress = false;
    Trainer full(averaged("full"), o);
    EXPECT_TRUE(full.run());
  }
  {
    TrainerOptions o;
    o.progress = false;
    o.max_steps = 3;
    Trainer part(averaged("part"), o);
    EXPECT_FALSE(part.run());
  }
  TrainerOptions o;
  o.progress = false;
  o.resume = dir.file("part/checkpoint_last.pt");
  Trainer rest(averaged("part"), o);
  EXPECT_TRUE(rest.run());
  // Both the averaged weights (the file's) and the trained ones resume exactly.
  expect_same_weights(dir.file("full/final.pt"), dir.file("part/final.pt"), 0.0);
  const StateDict full_trained =
      read_tensor_dict(*read_torch_file(dir.file("full/final.pt"))->get("training_model"), "full");
  const StateDict part_trained =
      read_tensor_dict(*read_torch_file(dir.file("part/final.pt"))->get("training_model"), "part");
  ASSERT_EQ(full_trained.size(), part_trained.size());
  double resumed_diff = 0, average_diff = 0;
  const WeightsFile file = read_weights(dir.file("full/final.pt"));
  for (size_t i = 0; i < full_trained.size(); ++i) {
    resumed_diff = std::max(
        resumed_diff, (full_trained[i].second - part_trained[i].second).abs().max().item<double>());
    ASSERT_EQ(file.state[i].first, full_trained[i].first);
    if (!full_trained[i].second.is_floating_point()) continue;
    average_diff = std::max(
        average_diff, (file.state[i].second - full_trained[i].second).abs().max().item<double>());
  }
  EXPECT_EQ(resumed_diff, 0.0);
  // The file's weights are the average, not the last step's (decay 0.5 over four steps).
  EXPECT_GT(average_diff, 1e-6);
}

// The photometric loss of every logged step of a run's log.jsonl.
std::vector<double> photometric_losses(const std::string& log_file) {
  std::ifstream log(log_file);
  std::vector<double> photometric;
  for (std::string line; std::getline(log, line);) {
    const auto at = line.find("\"loss_photometric\":");
    photometric.push_back(std::stod(line.substr(at + 19)));
  }
  return photometric;
}

TEST(Trainer, SelfSupervisedStageLowersThePhotometricLoss) {
  testing::TempDir dir;
  const std::string json = R"({
    "output": ")" + dir.file("ss") +
                           R"(", "maxdisp": 32, "seed": 2, "log_every": 1,
    "stages": [{"name": "real", "kind": "self_supervised",
       "dataset": {"kind": "synthetic", "count": 1, "height": 32, "width": 64, "seed": 8},
       "epochs": 8, "lr": 0.001, "crop": [32, 64]}]})";
  TrainerOptions o;
  o.progress = false;
  Trainer t(parse_train_config(json, "ss.json", dir.path().string()), o);
  ASSERT_TRUE(t.run());
  const std::vector<double> photometric = photometric_losses(dir.file("ss/log.jsonl"));
  ASSERT_EQ(photometric.size(), 8u);
  EXPECT_LT(photometric.back(), photometric.front());
}

TEST(Trainer, AnLShapedRigTrainsOnItsTopViewAlongColumns) {
  // Self-supervised on Top alone (the network's vertical volume, the loss's column warp).
  testing::TempDir dir;
  const std::string json = R"({
    "output": ")" + dir.file("ls") +
                           R"(", "maxdisp": 32, "seed": 2, "log_every": 1,
    "stages": [{"name": "top", "kind": "self_supervised",
       "dataset": {"kind": "synthetic", "count": 1, "height": 64, "width": 64, "seed": 8,
                   "layout": "l-shaped", "family": "objects"},
       "loss": {"photometric_views": "middle"},
       "epochs": 8, "lr": 0.001, "crop": [64, 64]}]})";
  TrainerOptions o;
  o.progress = false;
  Trainer t(parse_train_config(json, "ls.json", dir.path().string()), o);
  ASSERT_TRUE(t.run());
  const std::vector<double> photometric = photometric_losses(dir.file("ls/log.jsonl"));
  ASSERT_EQ(photometric.size(), 8u);
  EXPECT_LT(photometric.back(), photometric.front());
}

TEST(Trainer, InitLoadsTheGivenWeightsAndValidationRunsEveryNSteps) {
  testing::TempDir dir;
  ModelConfig c;
  c.maxdisp = 32;
  torch::manual_seed(99);
  TriStereoNet source(c);
  write_checkpoint(dir.file("init.pt"), *source);
  const std::string json = R"({"output": ")" + dir.file("run") + R"(", "maxdisp": 32,
    "init": "init.pt", "log_every": 1,
    "stages": [{"name": "s", "dataset": {"kind": "synthetic", "count": 4, "height": 32,
                "width": 64, "seed": 8}, "epochs": 2, "crop": [32, 64], "pair_share": 0.5,
                "augment": {"gain": 0.1, "scale": [0.9, 1.1]}}],
    "validation": {"dataset": {"kind": "synthetic", "count": 1, "height": 32, "width": 64,
                   "seed": 9}, "samples": 1, "every": 3, "pair": true, "resize": [0.5]}})";
  TrainerOptions o;
  o.progress = false;
  Trainer t(parse_train_config(json, "i.json", dir.path().string()), o);
  // Before any step the network holds the init file's weights, not the seed's.
  const StateDict want = module_state_dict(*source), got = module_state_dict(t.net());
  for (size_t i = 0; i < want.size(); ++i) {
    ASSERT_TRUE(torch::equal(want[i].second, got[i].second)) << want[i].first;
  }
  ASSERT_TRUE(t.run());
  std::ifstream log(dir.file("run/log.jsonl"));
  std::vector<int64_t> validated;
  for (std::string line; std::getline(log, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["type"] != "validation") continue;
    validated.push_back(j["step"].get<int64_t>());
    // "pair": true validates R fed as M too, "resize" the resized triples; the score is the
    // mean of the three EPEs.
    ASSERT_TRUE(j.contains("pair_epe")) << line;
    ASSERT_EQ(j["resized"].size(), 1u) << line;
    EXPECT_EQ(j["resized"][0]["factor"].get<double>(), 0.5);
    EXPECT_DOUBLE_EQ(j["score"].get<double>(),
                     (j["epe"].get<double>() + j["pair_epe"].get<double>() +
                      j["resized"][0]["epe"].get<double>()) /
                         3);
  }
  // Resized validation scores the resized ground truth: a quarter of the pixels.
  EXPECT_NEAR(static_cast<double>(t.validate(false, 0.5).pixels) / t.validate(false).pixels, 0.25,
              0.02);
  EXPECT_EQ(validated, (std::vector<int64_t>{3, 6}));  // 8 steps, every 3
  EXPECT_TRUE(std::filesystem::exists(dir.file("run/best.pt")));
  // Saved right after a pair validation, the checkpoints still name the recipe's ratio.
  for (const std::string name : {"run/best.pt", "run/checkpoint_last.pt"}) {
    EXPECT_EQ(read_weights(dir.file(name)).config->ratio, 2.0) << name;
  }
}

// "unguided": true validates the network without hints beside the guided one; the score is
// the mean of both, and the unguided figure is the network's with no hints given.
TEST(Trainer, UnguidedValidationScoresTheNetworkWithoutHintsToo) {
  testing::TempDir dir;
  const std::string json = R"({"output": ")" + dir.file("run") + R"(", "maxdisp": 32,
    "stages": [{"dataset": {"kind": "synthetic", "count": 2, "height": 32, "width": 64,
                "seed": 8}, "epochs": 1, "crop": [32, 64], "hints": {"share": 0.5}}],
    "validation": {"dataset": {"kind": "synthetic", "count": 1, "height": 32, "width": 64,
                   "seed": 9}, "samples": 1, "every": 1, "hints": "tri-sgm",
                   "unguided": true}})";
  TrainerOptions o;
  o.progress = false;
  Trainer t(parse_train_config(json, "u.json", dir.path().string()), o);
  ASSERT_TRUE(t.run());
  std::ifstream log(dir.file("run/log.jsonl"));
  int validations = 0;
  for (std::string line; std::getline(log, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["type"] != "validation") continue;
    ++validations;
    ASSERT_TRUE(j.contains("unguided_epe")) << line;
    EXPECT_DOUBLE_EQ(j["score"].get<double>(),
                     (j["epe"].get<double>() + j["unguided_epe"].get<double>()) / 2)
        << line;
  }
  EXPECT_EQ(validations, 2);
  // The unguided figure is the one of a validation that gives no hints.
  TrainConfig plain = parse_train_config(json, "u.json", dir.path().string());
  plain.validation_hints = HintOptions{};
  plain.validation_unguided = false;
  plain.output = dir.file("plain");
  Trainer p(plain, o);
  load_state_dict(p.net(), module_state_dict(t.net()));
  EXPECT_EQ(p.validate().epe, t.validate(false, 1, true).epe);
  // and differs from the guided one: tri-sgm gives this sample hints.
  EXPECT_NE(t.validate().epe, t.validate(false, 1, true).epe);
}

// "select": "pair" keeps as best.pt the checkpoint of the lowest pair EPE alone.
TEST(Trainer, ValidationSelectPairPicksBestByThePairEpe) {
  testing::TempDir dir;
  const std::string json = R"({"output": ")" + dir.file("run") + R"(", "maxdisp": 32,
    "stages": [{"dataset": {"kind": "synthetic", "count": 4, "height": 32, "width": 64,
                "seed": 8}, "epochs": 1, "crop": [32, 64]}],
    "validation": {"dataset": {"kind": "synthetic", "count": 1, "height": 32, "width": 64,
                   "seed": 9}, "samples": 1, "every": 1, "pair": true, "select": "pair"}})";
  TrainerOptions o;
  o.progress = false;
  Trainer t(parse_train_config(json, "s.json", dir.path().string()), o);
  ASSERT_TRUE(t.run());
  std::ifstream log(dir.file("run/log.jsonl"));
  double lowest = std::numeric_limits<double>::infinity();
  int validations = 0;
  for (std::string line; std::getline(log, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["type"] != "validation") continue;
    ++validations;
    EXPECT_EQ(j["score"].get<double>(), j["pair_epe"].get<double>()) << line;
    EXPECT_NE(j["epe"].get<double>(), j["pair_epe"].get<double>()) << line;
    lowest = std::min(lowest, j["pair_epe"].get<double>());
  }
  EXPECT_EQ(validations, 4);
  ModelConfig c;
  c.maxdisp = 32;
  TriStereoNet net(c);
  torch::optim::Adam adam(net->parameters());
  TrainPosition at;
  double best = 0;
  read_training_checkpoint(dir.file("run/best.pt"), *net, adam, at, best);
  EXPECT_EQ(best, lowest);
}

// Two ranks on loopback against one process accumulating the same two micro-batches.
TEST(Trainer, TwoRanksMatchOneProcessOnTheSameGlobalBatch) {
  testing::TempDir dir;
  for (const char* name : {"ddp", "single"}) {
    std::ofstream(dir.file(std::string(name) + ".json")) << tiny_config(dir.file(name));
  }
  const std::string bin = TRISTEREO_BINARY;
  const int port = 20000 + static_cast<int>(::getpid() % 20000);
  const std::string common = " --threads 1 train --no-progress --timeout 60 --master-port " +
                             std::to_string(port) + " --world-size 2 --config " +
                             dir.file("ddp.json");
  const std::string cmd = "(" + bin + common + " --rank 1 > " + dir.file("rank1.log") +
                          " 2>&1 &) ; " + bin + common + " --rank 0 > " + dir.file("rank0.log") +
                          " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << dir.file("rank0.log");
  // Rank 1 writes its final weights when it ends; give it a moment after rank 0.
  for (int i = 0; i < 100 && !std::filesystem::exists(dir.file("ddp/final_rank1.pt")); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const std::string single = bin + " --threads 1 train --no-progress --accumulate 2 --config " +
                             dir.file("single.json") + " > " + dir.file("single.log") + " 2>&1";
  ASSERT_EQ(std::system(single.c_str()), 0);
  expect_same_weights(dir.file("ddp/final.pt"), dir.file("ddp/final_rank1.pt"), 0.0);
  expect_same_weights(dir.file("ddp/final.pt"), dir.file("single/final.pt"), 1e-5,
                      /*parameters_only=*/true);
}

TEST(Trainer, MissingRankIsAClearErrorNotAHang) {
  testing::TempDir dir;
  std::ofstream(dir.file("c.json")) << tiny_config(dir.file("out"));
  const int port = 20000 + static_cast<int>((::getpid() + 7) % 20000);
  const auto start = std::chrono::steady_clock::now();
  const std::string cmd = std::string(TRISTEREO_BINARY) +
                          " train --no-progress --timeout 3 --world-size 2 --rank 0 "
                          "--master-port " +
                          std::to_string(port) + " --config " + dir.file("c.json") + " > " +
                          dir.file("log.txt") + " 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
  const std::string log = testing::read_text(dir.file("log.txt"));
  EXPECT_NE(log.find("could not join"), std::string::npos) << log;
}

}  // namespace
}  // namespace tristereo
