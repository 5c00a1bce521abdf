#include "infer/method_registry.h"

#include <gtest/gtest.h>

#include <set>

#include "core/error.h"
#include "infer/disparity_method.h"
#include "test_util.h"

namespace tristereo {
namespace {

TEST(MethodRegistry, EveryKindOnceEachNameReadBack) {
  std::set<MethodKind> kinds;
  for (const MethodInfo& m : method_registry()) {
    EXPECT_TRUE(kinds.insert(m.kind).second) << m.name;
    EXPECT_EQ(parse_method(m.name), m.kind);
    EXPECT_STREQ(method_name(m.kind), m.name);
  }
  EXPECT_EQ(kinds.size(), 3u);
  EXPECT_EQ(method_names(), (std::vector<std::string>{"net", "sgbm", "tri-sgm"}));
  EXPECT_EQ(method_names_text(), "net, sgbm or tri-sgm");
  EXPECT_EQ(method_names_text(true), "sgbm or tri-sgm");
  EXPECT_EQ(testing::thrown_message([] { parse_method("tri-sgx", "parameter /n/method"); }),
            "parameter /n/method 'tri-sgx': expected net, sgbm or tri-sgm");
}

TEST(MethodRegistry, WhatTheFrontEndsAskOfEachMethod) {
  EXPECT_FALSE(method_info(MethodKind::kNet).classical);
  EXPECT_TRUE(method_info(MethodKind::kSgbm).classical);
  EXPECT_TRUE(method_info(MethodKind::kTriSgm).classical);
  EXPECT_FALSE(method_info(MethodKind::kSgbm).has_confidence);
  EXPECT_DOUBLE_EQ(method_info(MethodKind::kSgbm).resolution, 1.0 / 16);  // its fixed point
  EXPECT_DOUBLE_EQ(method_info(MethodKind::kTriSgm).resolution, 1.0 / 256);
}

std::vector<std::string> variant_names(MethodKind kind, bool binocular) {
  MethodSettings m;
  m.method = kind;
  std::vector<std::string> names;
  for (const MethodSettings& v : eval_variants(m, binocular)) {
    names.push_back(v.method == MethodKind::kSgbm     ? sgbm_pair_name(v.sgbm_pair)
                    : v.method == MethodKind::kTriSgm ? tri_sgm_views_name(v.tri_sgm.views)
                                                      : method_name(v.method));
  }
  return names;
}

TEST(MethodRegistry, EvalComparesEachPairOfATripleAndAStereoPairsOnePair) {
  EXPECT_EQ(variant_names(MethodKind::kNet, false), (std::vector<std::string>{"net"}));
  EXPECT_EQ(variant_names(MethodKind::kSgbm, false), (std::vector<std::string>{"wide", "narrow"}));
  EXPECT_EQ(variant_names(MethodKind::kSgbm, true), (std::vector<std::string>{"wide"}));
  EXPECT_EQ(variant_names(MethodKind::kTriSgm, false),
            (std::vector<std::string>{"both", "wide", "narrow"}));
  EXPECT_EQ(variant_names(MethodKind::kTriSgm, true), (std::vector<std::string>{"both"}));
}

}  // namespace
}  // namespace tristereo
