#include "model/profile.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "test_util.h"

namespace tristereo {
namespace {

// The full 256x512 / maxdisp 192 figures against an independent reference profile.
TEST(Profile, MatchesReferenceProfileAt256x512) {
  std::ifstream in(testing::source_path("data/spec/profile_256x512.json"));
  ASSERT_TRUE(in);
  const auto ref = nlohmann::json::parse(in);
  TriStereoNet net{ModelConfig{}};
  const NetworkProfile p = profile_network(*net, 256, 512);
  EXPECT_EQ(p.params, ref["params_total"].get<int64_t>());
  EXPECT_EQ(p.layers.macs_thop, ref["macs_thop_total"].get<int64_t>());
  EXPECT_EQ(p.layers.macs, ref["macs_total"].get<int64_t>());
  EXPECT_NEAR(p.layers.macs_thop / 228.3e9, 1.0, 0.005);
  ASSERT_EQ(p.modules.size(), ref["per_module"].size());
  for (const auto& m : p.modules) {
    SCOPED_TRACE(m.name);
    ASSERT_TRUE(ref["per_module"].contains(m.name));
    EXPECT_EQ(m.macs.macs_thop, ref["per_module"][m.name]["macs_thop"].get<int64_t>());
    EXPECT_EQ(m.macs.macs, ref["per_module"][m.name]["macs"].get<int64_t>());
  }
  // Operations outside the layers, by hand: two correlation volumes over the valid cells
  // (x >= d), 320 products each; the 48 x 48 alignment on every narrow cell; one MAC per
  // probability in the soft-argmin.
  int64_t valid = 0;
  for (int64_t d = 0; d < 48; ++d) valid += 128 - d;
  for (const auto& [name, t] : p.operations) {
    if (name == "cost_volume") {
      EXPECT_EQ(t.macs, 2 * 320 * 64 * valid);
    } else if (name == "alignment") {
      EXPECT_EQ(t.macs, 40LL * 64 * 128 * 48 * 48);
    } else {
      EXPECT_EQ(name, "regression");
      EXPECT_EQ(t.macs, 192LL * 256 * 512);
    }
  }
}

TEST(Profile, CountsScaleWithInputAndVariant) {
  ModelConfig c;
  c.maxdisp = 64;
  TriStereoNet net{c};
  const auto small = profile_network(*net, 64, 128);
  const auto large = profile_network(*net, 128, 128);
  // Every layer's work is proportional to the number of pixels.
  EXPECT_EQ(2 * small.layers.macs, large.layers.macs);
  c.variant = "LR";
  TriStereoNet lr{c};
  const auto bino = profile_network(*lr, 64, 128);
  EXPECT_LT(bino.layers.macs, small.layers.macs);
  EXPECT_EQ(bino.params, small.params - 1856);  // no guided addition
}

}  // namespace
}  // namespace tristereo
