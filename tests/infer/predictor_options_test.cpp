#include "infer/predictor_options.h"

#include <gtest/gtest.h>

#include <array>
#include <cctype>
#include <map>
#include <set>

#include "core/error.h"
#include "infer/method_options.h"
#include "test_util.h"

namespace tristereo {
namespace {

std::vector<std::string> texts(const PredictorSettings& s) {
  std::vector<std::string> out;
  for (const PredictorOption& o : predictor_options()) out.push_back(o.text(s));
  return out;
}

TEST(PredictorOptions, NamesAreUniqueSnakeCaseAndNoneIsAMethodSetting) {
  std::set<std::string> names;
  for (const PredictorOption& o : predictor_options()) {
    EXPECT_TRUE(names.insert(o.name).second) << o.name;
    for (const char c : o.name)
      EXPECT_TRUE(std::islower(c) || std::isdigit(c) || c == '_') << o.name;
    EXPECT_FALSE(o.help.empty()) << o.name;
    EXPECT_FALSE(o.per_run) << o.name;  // eval takes every one
  }
  // A front end binds both tables into one namespace of options.
  for (const std::string& name : method_option_names()) EXPECT_EQ(names.count(name), 0u) << name;
  EXPECT_EQ(testing::thrown_message([] { predictor_option("refine", "Predictor: keyword refine"); })
                .rfind("Predictor: keyword refine: unknown (the settings are confidence_radius, "
                       "refine_radius, ",
                       0),
            0u);
}

TEST(PredictorOptions, EachDefaultReadsBackAndEachRowReachesItsOwnField) {
  const PredictorSettings defaults = front_end_predictor_settings();
  EXPECT_EQ(defaults.hints.source, HintSource::kTriSgm);  // infer's default
  EXPECT_EQ(defaults.veto_model, "bundled");
  EXPECT_EQ(defaults.pair_veto_model, "none");
  const std::map<std::string, std::string> other = {{"confidence_radius", "2.5"},
                                                    {"refine_radius", "3"},
                                                    {"refine_sigma", "7.5"},
                                                    {"refine_min_confidence", "0"},
                                                    {"upscale_target", "0"},
                                                    {"estimate_radius", "0"},
                                                    {"matcher_agreement", "0"},
                                                    {"matcher_trust", "0.25"},
                                                    {"matcher_holes", "network"},
                                                    {"matcher_veto", "3"},
                                                    {"matcher_veto_confidence", "1"},
                                                    {"matcher_veto_model", "none"},
                                                    {"matcher_pair_veto_model", "bundled"},
                                                    {"hint_min_confidence", "0.75"}};
  ASSERT_EQ(other.size(), predictor_options().size());
  const std::vector<std::string> before = texts(defaults);
  for (size_t i = 0; i < predictor_options().size(); ++i) {
    const PredictorOption& o = predictor_options()[i];
    PredictorSettings s = defaults;
    o.set(s, o.text(defaults), o.name);
    EXPECT_EQ(texts(s), before) << o.name << ": its default read back";
    o.set(s, other.at(o.name), o.name);
    std::vector<std::string> expected = before;
    expected[i] = other.at(o.name);
    EXPECT_EQ(texts(s), expected) << o.name;
    EXPECT_NO_THROW(s.validate()) << o.name << ": what the table takes, the predictor takes";
  }
}

TEST(PredictorOptions, ABadValueIsRefusedWithOneTextNamingWhatTheFrontEndCallsIt) {
  PredictorSettings s = front_end_predictor_settings();
  auto refused = [&s](const std::string& name, const std::string& text) {
    return testing::thrown_message([&] { predictor_option(name, "x").set(s, text, "--" + name); });
  };
  const std::vector<std::array<std::string, 3>> cases = {
      {"confidence_radius", "0", "must be above 0 and at most 1024, not 0"},
      {"refine_radius", "65", "must be a whole number between 0 and 64, not 65"},
      {"refine_radius", "2.5", "'2.5' is not a whole number"},
      {"refine_sigma", "0.05", "must be between 0.1 and 1000, not 0.05"},
      {"upscale_target", "1.5", "must be between 0 and 1, not 1.5"},
      {"matcher_agreement", "-1", "must be between 0 and 16, not -1"},
      {"matcher_veto_confidence", "0", "must be above 0 and at most 1, not 0"},
      {"matcher_holes", "fill", "must be network, bounded or background, not 'fill'"},
      {"matcher_veto_model", "", "must be none, bundled or a file, not empty"},
      {"hint_min_confidence", "inf", "must be a finite number, not inf"}};
  for (const auto& [name, value, says] : cases) {
    EXPECT_EQ(refused(name, value), "--" + name + ": " + says);
  }
  EXPECT_EQ(texts(s), texts(front_end_predictor_settings()));  // nothing refused was kept
}

TEST(PredictorOptions, TheVetoModelsAreReadWhenTheSettingsAreLoaded) {
  PredictorSettings s = front_end_predictor_settings();
  EXPECT_EQ(s.agreement.veto_model, nullptr);
  const PredictorSettings loaded = s.loaded();
  EXPECT_NE(loaded.agreement.veto_model, nullptr);       // bundled
  EXPECT_EQ(loaded.agreement.pair_veto_model, nullptr);  // none
  predictor_option("matcher_pair_veto_model", "x").set(s, "/nonexistent_veto.json", "x");
  EXPECT_NE(testing::thrown_message([&] { s.loaded(); }).find("/nonexistent_veto.json"),
            std::string::npos);
  predictor_option("matcher_veto_model", "x").set(s, "none", "x");
  predictor_option("matcher_pair_veto_model", "x").set(s, "bundled", "x");
  EXPECT_EQ(s.loaded().agreement.veto_model, nullptr);
  EXPECT_NE(s.loaded().agreement.pair_veto_model, nullptr);
}

}  // namespace
}  // namespace tristereo
