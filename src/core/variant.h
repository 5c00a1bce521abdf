#pragma once

#include <string>
#include <vector>

namespace tristereo {

// Where the narrow (Left-Middle) and wide (Left-Right) streams meet (docs/design.md §2).
enum class FusionLevel {
  kCost,          // on the cost volumes, before the pre-hourglass
  kPreHourglass,  // after the shared pre-hourglass, before the hourglass
  kHourglass,     // after the shared hourglass, before the head
  kNone,          // binocular baselines: one stream only
};

enum class FusionMethod { kAdd, kAvg, kMax, kTop, kCat, kGuidedAddition, kNone };

// Which pair a binocular baseline uses; trinocular variants use both.
enum class StreamPair { kBoth, kLeftMiddle, kLeftRight };

struct Variant {
  std::string name;
  FusionLevel level = FusionLevel::kPreHourglass;
  FusionMethod method = FusionMethod::kGuidedAddition;
  StreamPair pair = StreamPair::kBoth;

  bool trinocular() const { return pair == StreamPair::kBoth; }
};

// Parses a variant name ("pre_hg_ga", "cost_cat", "LM", ...); throws Error listing the valid
// names otherwise.
Variant parse_variant(const std::string& name);

// Every variant name, default first.
const std::vector<std::string>& variant_names();

inline constexpr const char* kDefaultVariant = "pre_hg_ga";

}  // namespace tristereo
