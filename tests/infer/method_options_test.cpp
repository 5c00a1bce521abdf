#include "infer/method_options.h"

#include <gtest/gtest.h>

#include <array>
#include <cctype>
#include <map>
#include <set>

#include "core/error.h"
#include "infer/cost_network_file.h"
#include "test_util.h"

namespace tristereo {
namespace {

// Every row's text, the settings as the table shows them.
std::vector<std::string> texts(const MethodSettings& m) {
  std::vector<std::string> out;
  for (const MethodOption& o : method_options()) out.push_back(o.text(m));
  return out;
}

TEST(MethodOptions, NamesAreUniqueSnakeCaseAndTheirFlagsDashed) {
  std::set<std::string> names, per_run;
  for (const MethodOption& o : method_options()) {
    EXPECT_TRUE(names.insert(o.name).second) << o.name;
    for (const char c : o.name)
      EXPECT_TRUE(std::islower(c) || std::isdigit(c) || c == '_') << o.name;
    EXPECT_FALSE(o.help.empty()) << o.name;
    if (o.per_run) per_run.insert(o.name);
  }
  EXPECT_EQ(per_run, (std::set<std::string>{"views", "fill", "sgbm_pair"}));
  EXPECT_EQ(command_line_flag(method_option("tri_sgm_median_sigma", "x").name),
            "--tri-sgm-median-sigma");
  EXPECT_EQ(method_option_names().front(), "views");
  EXPECT_EQ(testing::thrown_message([] {
              method_option("colour", "Matcher: keyword colour");
            }).rfind("Matcher: keyword colour: unknown (the settings are views, fill, ", 0),
            0u);
}

TEST(MethodOptions, EachDefaultReadsBackAndEachRowReachesItsOwnField) {
  const MethodSettings defaults = front_end_method_settings();
  EXPECT_EQ(defaults.tri_sgm.cost, parse_tri_sgm_cost(kDefaultTriSgmCost));
  EXPECT_TRUE(defaults.tri_sgm.fill);  // infer's dense map
  // A value other than the default for each row: it changes that row's text and no other's.
  const std::map<std::string, std::string> other = {{"views", "wide"},
                                                    {"fill", "false"},
                                                    {"sgbm_pair", "wide"},
                                                    {"cost", "census"},
                                                    {"cost_model", "my.json"},
                                                    {"learned_scale", "12.5"},
                                                    {"census_weight", "0"},
                                                    {"pair_learned_scale", "1"},
                                                    {"pair_census_weight", "3"},
                                                    {"tri_sgm_p1", "7"},
                                                    {"tri_sgm_p2", "200"},
                                                    {"intensity_weight", "1.5"},
                                                    {"intensity_cap", "16"},
                                                    {"gradient_weight", "0"},
                                                    {"gradient_cap", "255"},
                                                    {"tri_sgm_median", "5"},
                                                    {"tri_sgm_median_sigma", "0"},
                                                    {"tri_sgm_median_span", "4"}};
  ASSERT_EQ(other.size(), method_options().size());
  const std::vector<std::string> before = texts(defaults);
  for (size_t i = 0; i < method_options().size(); ++i) {
    const MethodOption& o = method_options()[i];
    MethodSettings m = defaults;
    o.set(m, o.text(defaults), o.name);
    EXPECT_EQ(texts(m), before) << o.name << ": its default read back";
    o.set(m, other.at(o.name), o.name);
    std::vector<std::string> expected = before;
    expected[i] = other.at(o.name);
    EXPECT_EQ(texts(m), expected) << o.name;
  }
}

TEST(MethodOptions, ABadValueIsRefusedWithOneTextNamingWhatTheFrontEndCallsIt) {
  MethodSettings m = front_end_method_settings();
  auto refused = [&m](const std::string& name, const std::string& text) {
    return testing::thrown_message([&] { method_option(name, "x").set(m, text, "--" + name); });
  };
  // name, value, what the front end then says (its name of the setting first)
  const std::vector<std::array<std::string, 3>> cases = {
      {"census_weight", "16.5", "must be between 0 and 16, not 16.5"},
      {"census_weight", "-0.1", "must be between 0 and 16, not -0.1"},
      {"learned_scale", "0", "must be between 0.001 and 1000, not 0"},
      {"tri_sgm_p1", "2001", "must be a whole number between 0 and 2000, not 2001"},
      {"tri_sgm_p1", "1.5", "'1.5' is not a whole number"},
      {"gradient_cap", "0x10",
       "'0x10' is not a decimal number (write it in decimal, without a leading 0)"},
      {"intensity_weight", "nan", "must be a finite number, not nan"},
      {"tri_sgm_median", "4", "must be 0 (off) or odd between 3 and 15, not 4"},
      {"tri_sgm_median", "17", "must be 0 (off) or odd between 3 and 15, not 17"},
      {"tri_sgm_median_sigma", "0.05", "must be 0 or between 0.1 and 1000, not 0.05"},
      {"views", "all", "must be both, wide or narrow, not 'all'"},
      {"cost", "sift", "must be census or learned, not 'sift'"},
      {"fill", "yes", "must be true or false, not 'yes'"},
      {"cost_model", "", "must be bundled or a file, not empty"}};
  for (const auto& [name, value, says] : cases) {
    EXPECT_EQ(refused(name, value), "--" + name + ": " + says);
  }
  // A refused value leaves the settings as they were; the bounds themselves are taken.
  EXPECT_EQ(texts(m), texts(front_end_method_settings()));
  method_option("census_weight", "x").set(m, "16", "x");
  method_option("tri_sgm_median", "x").set(m, "0", "x");
  method_option("tri_sgm_median_sigma", "x").set(m, "0.1", "x");
  EXPECT_DOUBLE_EQ(m.tri_sgm.census_weight, 16);
  EXPECT_EQ(m.tri_sgm.median, 0);
  EXPECT_DOUBLE_EQ(m.tri_sgm.median_sigma, 0.1);
}

TEST(MethodOptions, TheCostModelIsReadWhenTheMethodIsMade) {
  MethodSettings m = front_end_method_settings();
  method_option("cost_model", "x").set(m, "/nonexistent_cost.json", "x");
  EXPECT_EQ(m.tri_sgm.cost_network, nullptr);
  EXPECT_NE(testing::thrown_message([&] { m.loaded(); }).find("/nonexistent_cost.json"),
            std::string::npos);
  method_option("cost_model", "x").set(m, "bundled", "x");
  EXPECT_NE(m.loaded().tri_sgm.cost_network, nullptr);
  method_option("cost", "x").set(m, "census", "x");
  EXPECT_EQ(m.loaded().tri_sgm.cost_network, nullptr);  // census needs none
}

}  // namespace
}  // namespace tristereo
