#include "model/batch_norm_statistics.h"

#include "core/error.h"

namespace tristereo {

BatchNormStatistics parse_batch_norm_statistics(const std::string& name) {
  if (name == "running") return BatchNormStatistics::kRunning;
  if (name == "input") return BatchNormStatistics::kInput;
  throw Error("unknown batch-norm statistics '" + name + "' (expected running or input)");
}

const char* batch_norm_statistics_name(BatchNormStatistics s) {
  return s == BatchNormStatistics::kInput ? "input" : "running";
}

namespace {
thread_local bool g_input_statistics = false;
}  // namespace

InputStatisticsScope::InputStatisticsScope() : previous_(g_input_statistics) {
  g_input_statistics = true;
}

InputStatisticsScope::~InputStatisticsScope() { g_input_statistics = previous_; }

bool InputStatisticsScope::active() { return g_input_statistics; }

}  // namespace tristereo
