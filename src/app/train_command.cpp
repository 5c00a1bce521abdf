// `tristereo train --config FILE.json [--resume CKPT]`.

#include <spdlog/spdlog.h>

#include "app/commands.h"
#include "model/tristereo_net.h"
#include "train/trainer.h"

namespace tristereo::app {

namespace {

struct TrainCommandOptions {
  std::string config;
  TrainerOptions trainer;
  int rank = -1, world_size = -1, master_port = -1;
  std::string master_addr;
  std::string precision;  // empty: the recipe's
  int timeout = 120;
  std::string init, output;
  bool init_partial = false;
  int64_t seed = -1;
};

void run_train(TrainCommandOptions o) {
  TrainConfig config = read_train_config(o.config);
  if (!o.precision.empty()) config.precision = parse_precision(o.precision);
  if (!o.init.empty()) config.init = o.init;
  if (o.init_partial) config.init_partial = true;
  if (!o.output.empty()) config.output = o.output;
  if (o.seed >= 0) config.seed = static_cast<uint64_t>(o.seed);
  DistributedConfig& d = o.trainer.distributed;
  d = distributed_config_from_env();
  if (o.rank >= 0) d.rank = o.rank;
  if (o.world_size >= 0) d.world_size = o.world_size;
  if (!o.master_addr.empty()) d.master_addr = o.master_addr;
  if (o.master_port >= 0) d.master_port = o.master_port;
  d.timeout = std::chrono::seconds(o.timeout);
  if (d.enabled())
    spdlog::info("rank {} of {} (master {}:{})", d.rank, d.world_size, d.master_addr,
                 d.master_port);
  Trainer trainer(config, o.trainer);
  if (trainer.run() && d.rank == 0) {
    spdlog::info("training finished: {}/final.pt (log.jsonl, curves.png beside it)", config.output);
  }
}

}  // namespace

void add_train_command(CLI::App& app, std::function<void()>& run) {
  auto o = std::make_shared<TrainCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "train",
      "train TriStereoNet from a JSON recipe (supervised / self-supervised stages, iterative "
      "sequential rounds); data-parallel over processes with RANK/WORLD_SIZE/MASTER_ADDR/"
      "MASTER_PORT as torchrun sets them");
  cmd->add_option("--config", o->config, "training recipe (see configs/)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--resume", o->trainer.resume, "continue from this training checkpoint")
      ->check(CLI::ExistingFile);
  cmd->add_option("--init", o->init,
                  "start from these weights (any --weights file: bundled, exported, a PyTorch "
                  "state dict); overrides the recipe's \"init\"; ignored with --resume")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--init-partial", o->init_partial,
                "with --init: load the tensors that match (e.g. GwcNet's shared parts), list "
                "the rest");
  cmd->add_option("--output", o->output, "output folder (overrides the recipe's \"output\")");
  cmd->add_option("--seed", o->seed,
                  "seed of the sample order, crops and augmentation (overrides the recipe's; a "
                  "continued campaign run takes a new one so that it sees new draws)")
      ->check(at_least(0));
  cmd->add_option("--max-steps", o->trainer.max_steps,
                  "stop after this many optimizer steps in all (a checkpoint is written)")
      ->check(at_least(1));
  cmd->add_option("--accumulate", o->trainer.accumulation,
                  "micro-batches per optimizer step (gradients averaged)")
      ->capture_default_str()
      ->check(at_least(1));
  add_precision_option(*cmd, o->precision, " (default: the recipe's \"precision\", else fp32)");
  cmd->add_option("--rank", o->rank, "this process's rank (default: $RANK or 0)")
      ->check(at_least(0));
  cmd->add_option("--world-size", o->world_size, "number of processes ($WORLD_SIZE or 1)")
      ->check(at_least(1));
  cmd->add_option("--master-addr", o->master_addr, "rendezvous host ($MASTER_ADDR or 127.0.0.1)");
  cmd->add_option("--master-port", o->master_port, "rendezvous port ($MASTER_PORT or 29500)")
      ->check(between(1, 65535));
  cmd->add_option("--timeout", o->timeout, "seconds to wait for other ranks")
      ->capture_default_str()
      ->check(at_least(1));
  cmd->add_flag("!--no-progress", o->trainer.progress, "no progress bar");
  cmd->callback([o, &run] { run = [o] { run_train(*o); }; });
}

}  // namespace tristereo::app
