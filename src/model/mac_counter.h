#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace at {
class Tensor;
}

namespace tristereo {

// Multiply-accumulates of one module, under the two conventions docs/design.md §2 names.
struct MacTally {
  // Profiler convention (thop): transposed convolutions counted as output elements x in_channels
  // x k^3, batch norm 2 per element.
  int64_t macs_thop = 0;
  // True work: transposed convolutions counted per input element, batch norm not counted.
  int64_t macs = 0;
};

// Counts the multiply-accumulates of the layers that run on this thread while it is alive,
// from the real tensor shapes, grouped by the innermost MacScope. Layers call the record_*
// functions; they cost nothing when no counter is active.
class MacCounter {
 public:
  MacCounter();
  ~MacCounter();
  MacCounter(const MacCounter&) = delete;
  MacCounter& operator=(const MacCounter&) = delete;

  // Per scope, in the order scopes were first entered.
  const std::vector<std::pair<std::string, MacTally>>& per_scope() const { return tallies_; }
  MacTally total() const;

  // Record functions called by the layers (see layers.h).
  static void record_conv(const at::Tensor& weight, const at::Tensor& output);
  static void record_transposed_conv(const at::Tensor& weight, const at::Tensor& input,
                                     const at::Tensor& output);
  static void record_batch_norm(const at::Tensor& output);
  // Work that is not a layer (correlation, alignment, regression): same in both conventions.
  static void record_other(int64_t macs);

 private:
  friend class MacScope;
  void add(int64_t thop, int64_t macs);

  std::vector<std::pair<std::string, MacTally>> tallies_;
  std::vector<std::string> scopes_;
  MacCounter* previous_ = nullptr;
};

// Names the module (or operation) whose work is being counted ("feature_extraction",
// "cost_volume", "ga.narrow", ...); layers name theirs with StageScope (stage_scope.h).
class MacScope {
 public:
  explicit MacScope(std::string name);
  ~MacScope();
  MacScope(const MacScope&) = delete;
  MacScope& operator=(const MacScope&) = delete;

 private:
  bool active_ = false;
};

}  // namespace tristereo
