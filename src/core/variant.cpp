#include "core/variant.h"

#include <algorithm>

#include "core/error.h"

namespace tristereo {

namespace {

struct Entry {
  const char* name;
  FusionLevel level;
  FusionMethod method;
  StreamPair pair;
};

constexpr Entry kEntries[] = {
    {"pre_hg_ga", FusionLevel::kPreHourglass, FusionMethod::kGuidedAddition, StreamPair::kBoth},
    {"pre_hg_avg", FusionLevel::kPreHourglass, FusionMethod::kAvg, StreamPair::kBoth},
    {"pre_hg_top", FusionLevel::kPreHourglass, FusionMethod::kTop, StreamPair::kBoth},
    {"cost_add", FusionLevel::kCost, FusionMethod::kAdd, StreamPair::kBoth},
    {"cost_avg", FusionLevel::kCost, FusionMethod::kAvg, StreamPair::kBoth},
    {"cost_max", FusionLevel::kCost, FusionMethod::kMax, StreamPair::kBoth},
    {"cost_top", FusionLevel::kCost, FusionMethod::kTop, StreamPair::kBoth},
    {"cost_cat", FusionLevel::kCost, FusionMethod::kCat, StreamPair::kBoth},
    {"cost_ga", FusionLevel::kCost, FusionMethod::kGuidedAddition, StreamPair::kBoth},
    {"hg_avg", FusionLevel::kHourglass, FusionMethod::kAvg, StreamPair::kBoth},
    {"hg_top", FusionLevel::kHourglass, FusionMethod::kTop, StreamPair::kBoth},
    {"hg_ga", FusionLevel::kHourglass, FusionMethod::kGuidedAddition, StreamPair::kBoth},
    {"LM", FusionLevel::kNone, FusionMethod::kNone, StreamPair::kLeftMiddle},
    {"LR", FusionLevel::kNone, FusionMethod::kNone, StreamPair::kLeftRight},
};

}  // namespace

const std::vector<std::string>& variant_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const Entry& e : kEntries) out.emplace_back(e.name);
    return out;
  }();
  return names;
}

Variant parse_variant(const std::string& name) {
  for (const Entry& e : kEntries) {
    if (name == e.name) return Variant{e.name, e.level, e.method, e.pair};
  }
  std::string valid;
  for (const std::string& n : variant_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw Error("unknown variant '" + name + "'; valid variants: " + valid);
}

}  // namespace tristereo
