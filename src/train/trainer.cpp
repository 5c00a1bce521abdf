#include "train/trainer.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>

#include "core/error.h"
#include "core/file_util.h"
#include "core/output_target.h"
#include "core/process.h"
#include "core/progress.h"
#include "core/seed.h"
#include "data/augment.h"
#include "data/batch.h"
#include "eval/evaluation.h"
#include "infer/network_method.h"
#include "infer/predictor.h"
#include "io/state_dict.h"
#include "io/torch_file.h"
#include "model/precision.h"
#include "train/micro_batch.h"
#include "train/run_log.h"

namespace fs = std::filesystem;

namespace tristereo {

namespace {

std::atomic<bool> g_stop_requested{false};
void request_stop(int) { g_stop_requested = true; }

double stage_lr(const StageConfig& s, int64_t epoch) {
  double lr = s.lr;
  for (int m : s.milestones) {
    if (epoch >= m) lr *= s.gamma;
  }
  return lr;
}

}  // namespace

struct Trainer::Impl {
  std::unique_ptr<torch::optim::Adam> optimizer;
  std::unique_ptr<DataParallel> parallel;
  std::vector<std::unique_ptr<Dataset>> data;
  std::unique_ptr<Dataset> validation;
  std::ofstream log, train_tsv, val_tsv;
  double best_epe = std::numeric_limits<double>::infinity();
  bool leader = true;
  std::vector<torch::Tensor> params, buffers;  // what data parallelism averages / broadcasts
  std::unique_ptr<WeightAverage> average;      // "weight_average"; null when off
};

Trainer::Trainer(TrainConfig config, TrainerOptions options)
    : impl_(std::make_unique<Impl>()), config_(std::move(config)), options_(std::move(options)) {
  if (options_.accumulation < 1) throw Error("train: accumulation must be at least 1");
  torch::manual_seed(config_.seed);
  net_ = TriStereoNet(config_.model);
  impl_->optimizer = std::make_unique<torch::optim::Adam>(
      net_->parameters(), torch::optim::AdamOptions(config_.stages.front().lr));
  if (options_.distributed.enabled()) {
    impl_->parallel = std::make_unique<DataParallel>(options_.distributed);
    impl_->leader = options_.distributed.rank == 0;
    // Identical initial weights everywhere.
    std::vector<torch::Tensor> all;
    for (const auto& [k, t] : module_state_dict(*net_)) all.push_back(t);
    impl_->parallel->broadcast_from_rank0(all);
  }
  impl_->params = net_->parameters();
  impl_->buffers = net_->buffers();
  for (const StageConfig& s : config_.stages) impl_->data.push_back(s.dataset.open());
  if (config_.validate) impl_->validation = config_.validation.open();
  if (!config_.init.empty() && options_.resume.empty()) init_weights();
  if (config_.weight_average > 0) {
    impl_->average = std::make_unique<WeightAverage>(*net_, config_.weight_average);
  }
  if (!options_.resume.empty()) {
    read_training_checkpoint(options_.resume, *net_, *impl_->optimizer, position_, impl_->best_epe,
                             impl_->average.get());
    release_input(options_.resume);  // its checkpoint_last.pt is the run's own to write again
    spdlog::info("resumed from {} at step {} (round {}, stage {}, epoch {}, batch {})",
                 options_.resume, position_.step, position_.round, position_.stage, position_.epoch,
                 position_.batch);
  }
  std::error_code ec;
  fs::create_directories(config_.output, ec);
  if (ec) throw Error(config_.output + ": cannot create the output folder: " + ec.message());
  if (impl_->leader) {
    const auto mode = options_.resume.empty() ? std::ios::trunc : std::ios::app;
    if (!options_.resume.empty()) {
      for (const char* name : {"log.jsonl", "train.tsv", "validation.tsv"}) {
        truncate_log_after((fs::path(config_.output) / name).string(), position_.step);
      }
    }
    const auto log_file = [&](const char* name) {
      return output_target((fs::path(config_.output) / name).string());
    };
    impl_->log.open(log_file("log.jsonl"), mode);
    impl_->train_tsv.open(log_file("train.tsv"), mode);
    impl_->val_tsv.open(log_file("validation.tsv"), mode);
    if (!impl_->log) throw Error(config_.output + ": cannot write log.jsonl");
  }
}

Trainer::~Trainer() = default;

void Trainer::init_weights() {
  const WeightsFile w = read_weights(config_.init);
  release_input(config_.init);  // a run into the folder it starts from replaces its weights
  LoadOptions lo;
  lo.partial = config_.init_partial;
  const LoadReport report = load_state_dict(*net_, w.state, lo, config_.init);
  spdlog::info("initial weights from {}", config_.init);
  if (lo.partial) spdlog::info("{}", report.summary());
}

DisparityMetrics Trainer::validate(bool pair, double resize, bool unguided) {
  if (!impl_->validation) return {};
  const int64_t n = std::min<int64_t>(config_.validation_samples,
                                      static_cast<int64_t>(impl_->validation->size()));
  const int rank = options_.distributed.rank, world = options_.distributed.world_size;
  // The inference path users get: pair samples at ratio 1, triples at the recipe's; without
  // the edge refinement, the upscaling of small disparities, the matcher's agreement and the
  // estimate near the mode (the soft-argmin it trains), so that the score is the network's own and
  // comparable across runs.
  net_->set_batch_norm_statistics(config_.validation_batch_norm);
  std::vector<std::unique_ptr<DisparityMethod>> network;
  network.push_back(network_method(std::make_shared<Predictor>(
      net_, config_.precision,
      PredictorSettings::network_alone(unguided ? HintOptions{} : config_.validation_hints))));
  EvaluationOptions eo;
  eo.samples = n;
  eo.first = rank;  // each rank its share
  eo.stride = world;
  eo.pair_mode = pair;
  eo.resize = resize;
  eo.maxdisp = static_cast<double>(config_.model.maxdisp);
  eo.sparsification = false;
  eo.rig_ratio = config_.model.ratio;  // triples at the recipe's rig
  MetricSums sums = evaluate(*impl_->validation, network, eo).front().total.all;
  if (impl_->parallel) {
    const std::vector<double> all = impl_->parallel->sum(
        {static_cast<double>(sums.pixels), sums.abs_error, sums.rel_error,
         static_cast<double>(sums.d1_outliers), static_cast<double>(sums.px1_outliers),
         static_cast<double>(sums.rel1_outliers), static_cast<double>(sums.bad2_outliers),
         static_cast<double>(sums.gross_outliers)});
    sums.pixels = static_cast<int64_t>(all[0]);
    sums.abs_error = all[1];
    sums.rel_error = all[2];
    sums.d1_outliers = static_cast<int64_t>(all[3]);
    sums.px1_outliers = static_cast<int64_t>(all[4]);
    sums.rel1_outliers = static_cast<int64_t>(all[5]);
    sums.bad2_outliers = static_cast<int64_t>(all[6]);
    sums.gross_outliers = static_cast<int64_t>(all[7]);
  }
  return finalize(sums);
}

namespace {

void plot_curves(const std::string& dir) {
  if (!program_on_path("gnuplot")) return;
  // The script names files relative to the run's folder, where gnuplot runs: no path of the
  // user's reaches the script (gnuplot runs commands in backquotes) or a shell.
  const std::string script =
      "set terminal pngcairo size 900,600\n"
      "set output 'curves.png'\n"
      "set multiplot layout 2,1\n"
      "set title 'training loss'\nset xlabel 'step'\nset logscale y\n"
      "plot 'train.tsv' using 1:2 with lines title 'loss'\n"
      "unset logscale y\nset title 'validation EPE (px)'\n"
      "plot 'validation.tsv' using 1:2 with linespoints title 'EPE'\n"
      "unset multiplot\n";
  write_file_atomically((fs::path(dir) / "curves.gp").string(), script);
  if (run_process({"gnuplot", "curves.gp"}, {"", dir}) != 0) {
    spdlog::debug("gnuplot failed; no curves.png");
  }
}

}  // namespace

void Trainer::save(const std::string& name, const TrainPosition& resume_at) {
  if (!impl_->leader) return;
  write_training_checkpoint((fs::path(config_.output) / name).string(), *net_, *impl_->optimizer,
                            resume_at, impl_->best_epe, impl_->average.get());
}

namespace {

// One validation: the averaged weights' figures (the only weights' without averaging), and the
// trained ones' where averaging, so that the log shows what the average buys.
struct ValidationRound {
  DisparityMetrics triple, pair, unguided;
  std::vector<DisparityMetrics> resized;
  bool averaged = false;
  DisparityMetrics trained, trained_pair;
  std::vector<double> epes;  // the validated EPEs: trinocular; pair; unguided; each resize
  double score = 0;          // what selects best.pt
};

// The selection score: the mean of the validated EPEs, or the one the recipe selects by.
void score_validation(const TrainConfig& c, ValidationRound& v) {
  v.epes = {v.triple.epe};
  if (c.validation_pair) v.epes.push_back(v.pair.epe);
  if (c.validation_unguided) v.epes.push_back(v.unguided.epe);
  for (const DisparityMetrics& r : v.resized) v.epes.push_back(r.epe);
  v.score = std::accumulate(v.epes.begin(), v.epes.end(), 0.0) / static_cast<double>(v.epes.size());
  if (c.validation_select == ValidationSelect::kTrinocular) v.score = v.triple.epe;
  if (c.validation_select == ValidationSelect::kPair) v.score = v.pair.epe;
}

// The run log's line for a validation.
nlohmann::ordered_json validation_record(const TrainConfig& c, const ValidationRound& v,
                                         const TrainPosition& at, const std::string& stage) {
  const DisparityMetrics& m = v.triple;
  nlohmann::ordered_json j{{"type", "validation"}, {"step", at.step},   {"round", at.round},
                           {"stage", stage},       {"epoch", at.epoch}, {"epe", m.epe},
                           {"d1", m.d1},           {"px1", m.px1},      {"mre", m.mre},
                           {"pxre1", m.pxre1},     {"pixels", m.pixels}};
  if (c.validation_pair) {
    j["pair_epe"] = v.pair.epe;
    j["pair_d1"] = v.pair.d1;
  }
  if (c.validation_unguided) {
    j["unguided_epe"] = v.unguided.epe;
    j["unguided_d1"] = v.unguided.d1;
  }
  if (!v.resized.empty()) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (size_t i = 0; i < v.resized.size(); ++i) {
      list.push_back(
          {{"factor", c.validation_resize[i]}, {"epe", v.resized[i].epe}, {"d1", v.resized[i].d1}});
    }
    j["resized"] = list;
  }
  if (v.epes.size() > 1) j["score"] = v.score;
  if (v.averaged) {
    j["trained_epe"] = v.trained.epe;
    j["trained_d1"] = v.trained.d1;
    if (c.validation_pair) j["trained_pair_epe"] = v.trained_pair.epe;
  }
  return j;
}

// The console's lines for a validation.
void print_validation(const TrainConfig& c, const ValidationRound& v, const std::string& stage,
                      int64_t step, bool best) {
  std::string more;
  if (c.validation_pair) more += fmt::format("; pair {:.3f} px, {:.2f} %", v.pair.epe, v.pair.d1);
  if (c.validation_unguided) {
    more += fmt::format("; unguided {:.3f} px, {:.2f} %", v.unguided.epe, v.unguided.d1);
  }
  for (size_t i = 0; i < v.resized.size(); ++i) {
    more += fmt::format("; x{} {:.3f} px, {:.2f} %", c.validation_resize[i], v.resized[i].epe,
                        v.resized[i].d1);
  }
  spdlog::info("{} step {}: validation EPE {:.3f} px, D1 {:.2f} %{}{}", stage, step, v.triple.epe,
               v.triple.d1, more, best ? " (best)" : "");
  if (v.averaged) {
    spdlog::info("  (averaged weights; the trained ones: EPE {:.3f} px, D1 {:.2f} %{})",
                 v.trained.epe, v.trained.d1,
                 c.validation_pair ? fmt::format("; pair {:.3f} px", v.trained_pair.epe) : "");
  }
}

}  // namespace

void Trainer::validate_and_log(const std::string& stage, const TrainPosition& resume_at) {
  ValidationRound v;
  v.averaged = impl_->average != nullptr;
  if (v.averaged) {
    v.trained = validate(false);
    if (config_.validation_pair) v.trained_pair = validate(true);
  }
  {
    WeightAverage::Scope averaged(impl_->average.get());
    v.triple = validate(false);
    if (config_.validation_pair) v.pair = validate(true);
    if (config_.validation_unguided) v.unguided = validate(false, 1, true);
    for (double f : config_.validation_resize) v.resized.push_back(validate(false, f));
  }
  if (!impl_->leader) return;
  score_validation(config_, v);
  const bool best = v.score < impl_->best_epe;
  if (best) impl_->best_epe = v.score;
  impl_->log << validation_record(config_, v, position_, stage).dump() << "\n" << std::flush;
  impl_->val_tsv << position_.step << "\t" << v.triple.epe << "\t" << v.triple.d1 << "\n"
                 << std::flush;
  if (best) save("best.pt", resume_at);
  print_validation(config_, v, stage, position_.step, best);
  plot_curves(config_.output);
}

void Trainer::log_train(const StageConfig& st, double lr, double loss, double samples_per_s,
                        const LossTerms& last) {
  nlohmann::ordered_json j{{"type", "train"},
                           {"step", position_.step},
                           {"round", position_.round},
                           {"stage", st.name},
                           {"epoch", position_.epoch},
                           {"loss", loss},
                           {"loss_disparity", last.disparity},
                           {"loss_photometric", last.photometric},
                           {"loss_smoothness", last.smoothness},
                           {"lr", lr},
                           {"samples_per_s", samples_per_s}};
  impl_->log << j.dump() << "\n" << std::flush;
  impl_->train_tsv << position_.step << "\t" << loss << "\t" << lr << "\n" << std::flush;
}

bool Trainer::run() {
  g_stop_requested = false;
  auto previous_int = std::signal(SIGINT, request_stop);
  auto previous_term = std::signal(SIGTERM, request_stop);
  struct RestoreSignals {
    decltype(previous_int) i, t;
    ~RestoreSignals() {
      std::signal(SIGINT, i);
      std::signal(SIGTERM, t);
    }
  } restore{previous_int, previous_term};

  for (; position_.round < config_.rounds; ++position_.round, position_.stage = 0) {
    for (; position_.stage < static_cast<int64_t>(config_.stages.size());
         ++position_.stage, position_.epoch = 0) {
      if (!run_stage()) return false;
    }
  }
  if (impl_->leader) {
    plot_curves(config_.output);
    save("final.pt", position_);
  } else {
    // Every rank's final weights, so that anyone can check the ranks agree.
    write_checkpoint(
        (fs::path(config_.output) / fmt::format("final_rank{}.pt", options_.distributed.rank))
            .string(),
        *net_);
  }
  return true;
}

bool Trainer::run_stage() {
  const StageConfig& st = config_.stages[position_.stage];
  const Dataset& data = *impl_->data[position_.stage];
  const int64_t global =
      static_cast<int64_t>(st.batch) * options_.distributed.world_size * options_.accumulation;
  int64_t steps = static_cast<int64_t>(data.size()) / global;
  if (st.max_steps_per_epoch > 0) steps = std::min(steps, st.max_steps_per_epoch);
  if (steps == 0) {
    throw Error(config_.source + ": stage '" + st.name + "' has " + std::to_string(data.size()) +
                " samples, fewer than one global batch (" + std::to_string(global) + ")");
  }
  std::unique_ptr<ProgressBar> bar;
  if (impl_->leader && options_.progress) {
    bar = std::make_unique<ProgressBar>(
        fmt::format("round {}/{} {}", position_.round + 1, config_.rounds, st.name),
        steps * st.epochs - position_.epoch * steps - position_.batch, "steps");
  }
  for (; position_.epoch < st.epochs; ++position_.epoch, position_.batch = 0) {
    if (!run_epoch(st, data, steps, bar.get())) return false;
    if (impl_->validation && config_.validation_every == 0) {
      validate_and_log(st.name, position_.after_epoch());
    }
  }
  if (bar) bar->finish();
  save("checkpoint_last.pt", position_.after_stage());
  save(fmt::format("round{}_{}.pt", position_.round, st.name), position_.after_stage());
  return true;
}

bool Trainer::run_epoch(const StageConfig& st, const Dataset& data, int64_t steps,
                        ProgressBar* bar) {
  const double lr = stage_lr(st, position_.epoch);
  for (auto& group : impl_->optimizer->param_groups()) {
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
  }
  // The epoch's order and crops follow from the seed and the position alone, so a resumed run
  // sees exactly the samples an uninterrupted one would.
  const uint64_t epoch_seed =
      mix_seed(mix_seed(mix_seed(config_.seed, position_.round), position_.stage), position_.epoch);
  std::vector<int64_t> order(data.size());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 shuffle_rng(epoch_seed);
  std::shuffle(order.begin(), order.end(), shuffle_rng);
  const int64_t global =
      static_cast<int64_t>(st.batch) * options_.distributed.world_size * options_.accumulation;
  auto window_start = std::chrono::steady_clock::now();
  double window_loss = 0;
  int64_t window_steps = 0;
  int64_t truth_pixels = 0, batches = 0;  // what the disparity term saw in this epoch
  for (; position_.batch < steps; ++position_.batch) {
    LossTerms last;
    const double loss = train_step(st, data, order, epoch_seed, last);
    ++position_.step;
    truth_pixels += last.supervised_pixels;
    ++batches;
    window_loss += loss;
    ++window_steps;
    if (bar) bar->advance(1, fmt::format("loss {:.4f} lr {:.2g}", loss, lr));
    if (impl_->leader && position_.step % config_.log_every == 0) {
      const auto now = std::chrono::steady_clock::now();
      const double secs = std::chrono::duration<double>(now - window_start).count();
      log_train(st, lr, window_loss / window_steps,
                static_cast<double>(window_steps * global) / std::max(secs, 1e-9), last);
      window_start = now;
      window_loss = 0;
      window_steps = 0;
    }
    if (impl_->validation && config_.validation_every > 0 &&
        position_.step % config_.validation_every == 0) {
      validate_and_log(st.name, position_.after_batch());
    }
    const bool stop =
        g_stop_requested || (options_.max_steps > 0 && position_.step >= options_.max_steps);
    if (stop || (config_.checkpoint_every > 0 && position_.step % config_.checkpoint_every == 0)) {
      save("checkpoint_last.pt", position_.after_batch());
    }
    if (stop && !g_stop_requested) check_supervised(st, truth_pixels, batches);
    if (stop) {
      if (bar) bar->finish();
      spdlog::info("stopped at step {}; resume with --resume {}", position_.step,
                   (fs::path(config_.output) / "checkpoint_last.pt").string());
      position_ = position_.after_batch();
      return false;
    }
  }
  check_supervised(st, truth_pixels, batches);
  return true;
}

void Trainer::check_supervised(const StageConfig& st, int64_t truth_pixels, int64_t batches) const {
  if (st.loss.lambda_d <= 0 || truth_pixels > 0 || batches == 0) return;
  throw Error(fmt::format(
      "stage '{}': no ground-truth pixel with 0 < d < {:g} in {} batch(es): its disparity files "
      "hold none (empty, invalid, NaN or beyond maxdisp), so the disparity term learns nothing",
      st.name, st.loss.maxdisp, batches));
}

double Trainer::train_step(const StageConfig& st, const Dataset& data,
                           const std::vector<int64_t>& order, uint64_t epoch_seed,
                           LossTerms& last) {
  const int world = options_.distributed.world_size, rank = options_.distributed.rank;
  const int accum = options_.accumulation;
  const int64_t global = static_cast<int64_t>(st.batch) * world * accum;
  net_->train();
  impl_->optimizer->zero_grad();
  double step_loss = 0;
  for (int a = 0; a < accum; ++a) {
    const int64_t first_slot =
        position_.batch * global + (static_cast<int64_t>(a) * world + rank) * st.batch;
    bool pair = false;
    const Batch b = micro_batch(data, st, config_.model, order, epoch_seed, first_slot, pair);
    const double ratio = run_ratio(pair, config_.model.ratio);
    LossConfig loss = st.loss;
    if (pair) loss.ratio = ratio;
    const RigLayout layout = b.l_shaped ? RigLayout::kLShaped : RigLayout::kInline;
    std::vector<torch::Tensor> outputs;
    {
      PrecisionScope scope(config_.precision);
      outputs = net_->forward(normalize_imagenet(b.left), normalize_imagenet(b.middle),
                              normalize_imagenet(b.right), b.hints, ratio, layout);
    }
    for (auto& o : outputs) o = o.to(torch::kFloat32);
    last = training_loss(outputs, b.left, b.middle, b.right, b.disparity, b.valid, loss, layout);
    (last.total / accum).backward();
    step_loss += last.total.item<double>() / accum;
  }
  if (impl_->parallel) impl_->parallel->average_gradients(impl_->params);
  impl_->optimizer->step();
  if (impl_->average) impl_->average->update();
  if (impl_->parallel) impl_->parallel->broadcast_from_rank0(impl_->buffers);
  return step_loss;
}

}  // namespace tristereo
