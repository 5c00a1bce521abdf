#pragma once

// Data-parallel training across processes with LibTorch's c10d: a TCPStore rendezvous configured
// like torchrun (RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT) and ProcessGroupGloo all-reduce of
// the gradients (NCCL where LibTorch is built with CUDA is the same call on a CUDA group).

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace c10d {
class ProcessGroup;
}

namespace tristereo {

struct DistributedConfig {
  int rank = 0;
  int world_size = 1;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  std::chrono::seconds timeout{120};

  bool enabled() const { return world_size > 1; }
};

// Fills from RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT where set (flags override later).
DistributedConfig distributed_config_from_env();

class DataParallel {
 public:
  // Joins the group; a rank that does not arrive within the timeout makes this throw Error.
  explicit DataParallel(const DistributedConfig& config);
  ~DataParallel();

  // Averages the gradients of `params` over the ranks (one flattened all-reduce).
  void average_gradients(const std::vector<torch::Tensor>& params);
  // Copies rank 0's tensors (BN running statistics) to every rank, as PyTorch DDP does.
  void broadcast_from_rank0(const std::vector<torch::Tensor>& tensors);
  // Sum of one number over the ranks (for logs).
  double sum(double value);
  // Element-wise sums over the ranks, in one all-reduce.
  std::vector<double> sum(const std::vector<double>& values);

  const DistributedConfig& config() const { return config_; }

 private:
  void wait(const std::string& what, const std::function<void()>& op);
  DistributedConfig config_;
  c10::intrusive_ptr<c10d::ProcessGroup> group_;
};

}  // namespace tristereo
