#include "model/mac_counter.h"

#include <ATen/ATen.h>

namespace tristereo {

namespace {
thread_local MacCounter* g_active = nullptr;
}  // namespace

MacCounter::MacCounter() : previous_(g_active) { g_active = this; }

MacCounter::~MacCounter() { g_active = previous_; }

MacTally MacCounter::total() const {
  MacTally sum;
  for (const auto& [name, tally] : tallies_) {
    sum.macs_thop += tally.macs_thop;
    sum.macs += tally.macs;
  }
  return sum;
}

void MacCounter::add(int64_t thop, int64_t macs) {
  const std::string scope = scopes_.empty() ? std::string("other") : scopes_.back();
  for (auto& [name, tally] : tallies_) {
    if (name == scope) {
      tally.macs_thop += thop;
      tally.macs += macs;
      return;
    }
  }
  tallies_.push_back({scope, MacTally{thop, macs}});
}

void MacCounter::record_conv(const at::Tensor& weight, const at::Tensor& output) {
  if (!g_active) return;
  // weight: out x in/groups x k...: each output element takes in/groups x k^n products.
  const int64_t macs = output.numel() * (weight.numel() / weight.size(0));
  g_active->add(macs, macs);
}

void MacCounter::record_transposed_conv(const at::Tensor& weight, const at::Tensor& input,
                                        const at::Tensor& output) {
  if (!g_active) return;
  // weight: in x out x k...
  const int64_t kernel = weight.numel() / (weight.size(0) * weight.size(1));
  const int64_t thop = output.numel() * weight.size(0) * kernel;
  const int64_t macs = input.numel() * weight.size(1) * kernel;
  g_active->add(thop, macs);
}

void MacCounter::record_batch_norm(const at::Tensor& output) {
  if (!g_active) return;
  g_active->add(2 * output.numel(), 0);
}

void MacCounter::record_other(int64_t macs) {
  if (!g_active) return;
  g_active->add(macs, macs);
}

MacScope::MacScope(std::string name) {
  if (g_active) {
    g_active->scopes_.push_back(std::move(name));
    active_ = true;
  }
}

MacScope::~MacScope() {
  if (active_ && g_active) g_active->scopes_.pop_back();
}

}  // namespace tristereo
