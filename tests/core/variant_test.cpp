#include "core/variant.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace tristereo {

TEST(Variant, ParsesEveryNameBackToItself) {
  for (const auto& name : variant_names()) EXPECT_EQ(parse_variant(name).name, name);
  EXPECT_EQ(variant_names().size(), 14u);
  EXPECT_EQ(variant_names().front(), kDefaultVariant);
}

TEST(Variant, DefaultIsPreHourglassGuidedAddition) {
  const Variant v = parse_variant("pre_hg_ga");
  EXPECT_EQ(v.level, FusionLevel::kPreHourglass);
  EXPECT_EQ(v.method, FusionMethod::kGuidedAddition);
  EXPECT_TRUE(v.trinocular());
  EXPECT_FALSE(parse_variant("LM").trinocular());
}

TEST(Variant, UnknownNameListsValidOnes) {
  try {
    parse_variant("pre_hg_sum");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pre_hg_sum"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cost_cat"), std::string::npos);
  }
}

}  // namespace tristereo
