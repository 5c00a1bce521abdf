#include "train/distributed.h"

#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <cstdlib>

#include "core/error.h"

namespace tristereo {

namespace {
int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  if (*end != '\0')
    throw Error(std::string("environment variable ") + name + "='" + v + "' is not an integer");
  return static_cast<int>(x);
}
}  // namespace

DistributedConfig distributed_config_from_env() {
  DistributedConfig c;
  c.rank = env_int("RANK", 0);
  c.world_size = env_int("WORLD_SIZE", 1);
  if (const char* a = std::getenv("MASTER_ADDR"); a && *a) c.master_addr = a;
  c.master_port = env_int("MASTER_PORT", c.master_port);
  return c;
}

DataParallel::DataParallel(const DistributedConfig& c) : config_(c) {
  if (c.world_size < 1 || c.rank < 0 || c.rank >= c.world_size) {
    throw Error("distributed: rank " + std::to_string(c.rank) + " is not in [0, world size " +
                std::to_string(c.world_size) + ")");
  }
  const std::string where = c.master_addr + ":" + std::to_string(c.master_port);
  try {
    c10d::TCPStoreOptions opts;
    opts.port = static_cast<uint16_t>(c.master_port);
    opts.isServer = c.rank == 0;
    opts.numWorkers = c.world_size;
    opts.waitWorkers = true;
    opts.timeout = c.timeout;
    auto store = c10::make_intrusive<c10d::TCPStore>(c.master_addr, opts);
    auto prefixed = c10::make_intrusive<c10d::PrefixStore>("tristereo", store);
    auto options = c10d::ProcessGroupGloo::Options::create(c.timeout);
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(c.master_addr));
    group_ = c10::make_intrusive<c10d::ProcessGroupGloo>(prefixed, c.rank, c.world_size, options);
  } catch (const std::exception& e) {
    throw Error("distributed: rank " + std::to_string(c.rank) + " of " +
                std::to_string(c.world_size) + " could not join the group at " + where +
                " within " + std::to_string(c.timeout.count()) +
                " s (is every rank started, "
                "with the same MASTER_ADDR/MASTER_PORT?): " +
                e.what());
  }
}

DataParallel::~DataParallel() = default;

void DataParallel::wait(const std::string& what, const std::function<void()>& op) {
  try {
    op();
  } catch (const std::exception& e) {
    throw Error("distributed: rank " + std::to_string(config_.rank) + ": " + what +
                " failed (a rank died or stopped answering within " +
                std::to_string(config_.timeout.count()) + " s): " + e.what());
  }
}

void DataParallel::average_gradients(const std::vector<torch::Tensor>& params) {
  std::vector<torch::Tensor> grads;
  for (const auto& p : params) {
    grads.push_back(p.grad().defined() ? p.grad().reshape(-1) : torch::zeros({p.numel()}));
  }
  std::vector<torch::Tensor> flat{torch::cat(grads)};
  wait("gradient all-reduce", [&] { group_->allreduce(flat)->wait(); });
  flat[0].div_(config_.world_size);
  int64_t offset = 0;
  torch::NoGradGuard no_grad;
  for (const auto& p : params) {
    const int64_t n = p.numel();
    if (p.grad().defined()) p.grad().copy_(flat[0].narrow(0, offset, n).view_as(p));
    offset += n;
  }
}

void DataParallel::broadcast_from_rank0(const std::vector<torch::Tensor>& tensors) {
  if (tensors.empty()) return;
  std::vector<torch::Tensor> parts;
  for (const auto& t : tensors) parts.push_back(t.to(torch::kFloat64).reshape(-1));
  std::vector<torch::Tensor> flat{torch::cat(parts)};
  wait("buffer broadcast", [&] { group_->broadcast(flat)->wait(); });
  int64_t offset = 0;
  torch::NoGradGuard no_grad;
  for (const auto& t : tensors) {
    const int64_t n = t.numel();
    t.copy_(flat[0].narrow(0, offset, n).view_as(t).to(t.dtype()));
    offset += n;
  }
}

double DataParallel::sum(double value) { return sum(std::vector<double>{value}).front(); }

std::vector<double> DataParallel::sum(const std::vector<double>& values) {
  std::vector<torch::Tensor> t{
      torch::tensor(values, torch::kFloat64).reshape({static_cast<int64_t>(values.size())})};
  wait("all-reduce", [&] { group_->allreduce(t)->wait(); });
  const torch::Tensor out = t[0].contiguous();
  return std::vector<double>(out.data_ptr<double>(), out.data_ptr<double>() + values.size());
}

}  // namespace tristereo
