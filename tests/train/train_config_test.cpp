#include "train/train_config.h"

#include <gtest/gtest.h>

#include <filesystem>

#include <algorithm>

#include "core/error.h"
#include "test_util.h"

namespace tristereo {
namespace {

TEST(TrainConfig, ErrorsNameTheField) {
  auto message = [](const std::string& json) {
    try {
      parse_train_config(json, "c.json", ".");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{").find("not valid JSON"), std::string::npos);
  EXPECT_NE(message(R"({"stages": []})").find("stages"), std::string::npos);
  EXPECT_NE(message(R"({"stages": [{"dataset": {"kind": "carla", "root": "r"}, "epochs": "x"}]})")
                .find("stages[0].epochs"),
            std::string::npos);
  EXPECT_NE(message(R"({"stages": [{"dataset": {"kind": "synthetic"}}]})")
                .find("stages[0].dataset.count"),
            std::string::npos);
  EXPECT_NE(message(R"({"stages": [{"kind": "self_supervised", "loss": {"lambda_d": 1},
                       "dataset": {"kind": "synthetic", "count": 2}}]})")
                .find("lambda_d"),
            std::string::npos);
  EXPECT_NE(
      message(R"({"maxdisp": 40, "stages": [{"dataset": {"kind": "synthetic", "count": 2}}]})")
          .find("maxdisp"),
      std::string::npos);
  // Nonsense values name their key and the bound.
  EXPECT_NE(message(R"({"checkpoint_every": 0,
                       "stages": [{"dataset": {"kind": "synthetic", "count": 2}}]})")
                .find("c.json: checkpoint_every must be at least 1"),
            std::string::npos);
  EXPECT_NE(message(R"({"checkpoint_every": -3,
                       "stages": [{"dataset": {"kind": "synthetic", "count": 2}}]})")
                .find("got -3"),
            std::string::npos);
  EXPECT_NE(message(R"({"stages": [{"dataset": {"kind": "synthetic", "count": 2}, "lr": 1e300}]})")
                .find("c.json: stages[0].lr must be in (0, 1], got 1e+300"),
            std::string::npos);
  // A typo is an error that names it, at any level.
  EXPECT_NE(message(R"({"stages": [{"dataset": {"kind": "synthetic", "count": 2},
                                    "milestone": [1]}]})")
                .find("stages[0].milestone"),
            std::string::npos);
  EXPECT_NE(message(R"({"checkpoint_evry": 5,
                       "stages": [{"dataset": {"kind": "synthetic", "count": 2}}]})")
                .find("checkpoint_evry"),
            std::string::npos);
  EXPECT_NE(message(R"({"stages": [{"dataset": {"kind": "synthetic", "count": 2},
                                    "augment": {"scale": [1.2, 0.8]}}]})")
                .find("stages[0].augment"),
            std::string::npos);
  // Found by fuzz/recipe_fuzzer.cpp: a number cast to a type it does not fit (undefined for
  // 1e300 as int); a fraction where a count is meant, or a negative seed, was silently changed.
  for (const char* bad : {R"("epochs": 1e300)", R"("epochs": 2.5)", R"("batch": 4294967297)",
                          R"("crop": [64.5, 128])"}) {
    const std::string m =
        message(std::string(R"({"stages": [{"dataset": {"kind": "synthetic", "count": 2}, )") +
                bad + "}]}");
    EXPECT_NE(m.find("stages[0]."), std::string::npos) << m;
    EXPECT_NE(m.find("out of range"), std::string::npos) << m;
  }
  EXPECT_NE(message(R"({"seed": -1, "stages": [{"dataset": {"kind": "synthetic", "count": 2}}]})")
                .find("seed has the wrong type or is out of range (-1)"),
            std::string::npos);
  EXPECT_NE(message(R"({"stages": [{"dataset": {"kind": "synthetic", "count": 2}}],
                       "validation": {"dataset": {"kind": "synthetic", "count": 2},
                                      "batch_norm": "batch"}})")
                .find("validation.batch_norm: unknown batch-norm statistics 'batch'"),
            std::string::npos);
  for (const char* factors : {"[1]", "[0]", "[0.5, 9]"}) {
    EXPECT_NE(message(std::string(R"({"stages": [{"dataset": {"kind": "synthetic", "count": 2}}],
                       "validation": {"dataset": {"kind": "synthetic", "count": 2},
                                      "resize": )") +
                      factors + "}}")
                  .find("validation.resize lists factors in [0.05, 8] other than 1"),
              std::string::npos)
        << factors;
  }
  EXPECT_NE(message(R"({"stages": [{"dataset": {"kind": "synthetic", "count": 2}}],
                       "validation": {"dataset": {"kind": "synthetic", "count": 2},
                                      "pair": true, "select": "best"}})")
                .find("validation.select 'best' is none of mean, trinocular, pair"),
            std::string::npos);
  EXPECT_NE(message(R"({"stages": [{"dataset": {"kind": "synthetic", "count": 2}}],
                       "validation": {"dataset": {"kind": "synthetic", "count": 2},
                                      "select": "pair"}})")
                .find("validation.select 'pair' needs \"pair\": true"),
            std::string::npos);
  EXPECT_NE(message(R"({"weight_average": 1.0,
                       "stages": [{"dataset": {"kind": "synthetic", "count": 2}}]})")
                .find("weight_average must be 0 (off) or a decay in [0.5, 1)"),
            std::string::npos);
  EXPECT_NE(message(R"({"precision": "fp16",
                       "stages": [{"dataset": {"kind": "synthetic", "count": 2}}]})")
                .find("precision 'fp16'"),
            std::string::npos);
  EXPECT_NE(message(R"({"stages": [{"dataset": {"kind": "folder", "root": "r",
                                    "proxy_labels": {"min_conf": 0.5}}}]})")
                .find("stages[0].dataset.proxy_labels.min_conf"),
            std::string::npos);
  EXPECT_NE(message(R"({"stages": [{"dataset": {"kind": "folder", "root": "r",
                                    "proxy_labels": {"min_confidence": 2}}}]})")
                .find("min_confidence"),
            std::string::npos);
  EXPECT_NE(message(R"({"stages": [{"dataset": {"kind": "folder", "root": "r",
                                    "proxy_labels": {"p1": 500}}}]})")
                .find("proxy_labels: proxy labels: tri-sgm: need 0 <= P1 <= P2"),
            std::string::npos);
  EXPECT_NE(message(R"({"stages": [{"dataset": {"kind": "synthetic", "count": 2}}],
                       "validation": {"dataset": {"kind": "folder", "root": "r",
                                      "proxy_labels": {}}}})")
                .find("true ground truth"),
            std::string::npos);
}

TEST(TrainConfig, GuidedStagesReadTheirHintsAndNameBadOnes) {
  const TrainConfig c = parse_train_config(
      R"({"stages": [{"dataset": {"kind": "synthetic", "count": 2},
                      "hints": {"share": 0.8, "tri_sgm_share": 0.25, "density": [0.1, 0.5],
                                "noise": 1.5, "outliers": 0.02, "min_confidence": 0.7}}],
          "validation": {"dataset": {"kind": "synthetic", "count": 2}, "hints": "tri-sgm"}})",
      "c.json", ".");
  const HintTraining& h = c.stages[0].hints;
  EXPECT_EQ(h.share, 0.8);
  EXPECT_EQ(h.tri_sgm_share, 0.25);
  EXPECT_EQ(h.density_min, 0.1);
  EXPECT_EQ(h.density_max, 0.5);
  EXPECT_EQ(h.noise, 1.5);
  EXPECT_EQ(h.outliers, 0.02);
  EXPECT_EQ(h.min_confidence, 0.7);
  EXPECT_EQ(c.validation_hints.source, HintSource::kTriSgm);
  EXPECT_FALSE(parse_train_config(R"({"stages": [{"dataset": {"kind": "synthetic", "count": 2}}]})",
                                  "c.json", ".")
                   .stages[0]
                   .hints.enabled());
  auto message = [](const std::string& stage_hints, const std::string& validation_hints) {
    const std::string json =
        R"({"stages": [{"dataset": {"kind": "synthetic", "count": 2}, "hints": )" + stage_hints +
        R"(}], "validation": {"dataset": {"kind": "synthetic", "count": 2}, "hints": ")" +
        validation_hints + R"("}})";
    try {
      parse_train_config(json, "c.json", ".");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  for (const char* bad : {R"({"share": 1.5})", R"({"density": [0.5, 0.1]})",
                          R"({"density": [0.1]})", R"({"noise": -1})", R"({"outlier": 0.1})"}) {
    const std::string m = message(bad, "none");
    EXPECT_NE(m.find("stages[0].hints"), std::string::npos) << bad << ": " << m;
  }
  EXPECT_NE(message("{}", "lidar").find("validation.hints"), std::string::npos);
  EXPECT_FALSE(c.validation_unguided);
  // "unguided": the network without hints validated beside the guided one; only with hints.
  auto unguided = [](const std::string& hints) {
    return parse_train_config(R"({"stages": [{"dataset": {"kind": "synthetic", "count": 2}}],
        "validation": {"dataset": {"kind": "synthetic", "count": 2}, "unguided": true,
                       "hints": ")" +
                                  hints + R"("}})",
                              "c.json", ".");
  };
  EXPECT_TRUE(unguided("tri-sgm").validation_unguided);
  try {
    unguided("none");
    ADD_FAILURE() << "unguided validation without hints was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("validation.unguided needs \"hints\": \"tri-sgm\""),
              std::string::npos)
        << e.what();
  }
  // Hints sample the labels: a self-supervised stage has none.
  EXPECT_THROW(parse_train_config(R"({"stages": [{"kind": "self_supervised",
                                      "dataset": {"kind": "synthetic", "count": 2},
                                      "hints": {"share": 0.5}}]})",
                                  "c.json", "."),
               Error);
}

TEST(TrainConfig, ValidationSelectDefaultsToTheMean) {
  auto select = [](const std::string& extra) {
    return parse_train_config(R"({"stages": [{"dataset": {"kind": "synthetic", "count": 2}}],
                       "validation": {"dataset": {"kind": "synthetic", "count": 2},
                                      "pair": true)" +
                                  extra + "}}",
                              "c.json", ".")
        .validation_select;
  };
  EXPECT_EQ(select(""), ValidationSelect::kMean);
  EXPECT_EQ(select(R"(, "select": "trinocular")"), ValidationSelect::kTrinocular);
  EXPECT_EQ(select(R"(, "select": "pair")"), ValidationSelect::kPair);
}

TEST(TrainConfig, HeldOutSetsNeverEnterTraining) {
  auto message = [](const std::string& json) {
    try {
      parse_train_config(json, "c.json", testing::source_path(""));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string stage =
      R"("stages": [{"dataset": {"kind": "middlebury_views", "root": "../shared/data",
                                 "sets": ["middlebury2005/Art", "middlebury2006/Baby2"]}}])";
  const std::string validation =
      R"("validation": {"dataset": {"kind": "middlebury", "root": "data/samples/middlebury2005",
                                    "sets": ["Art"]}})";
  // Art validates, so training on it is refused; so is a set listed as held out.
  EXPECT_NE(message("{" + stage + ", " + validation + "}").find("'Art', a held-out"),
            std::string::npos);
  EXPECT_NE(message("{" + stage + R"(, "held_out": ["Baby2"]})").find("'Baby2'"),
            std::string::npos);
  EXPECT_EQ(message("{" + stage + "}"), "no error");
}

// The 13 training sets; none of them the validation or test sets or another that the recipe
// holds out.
void expect_held_out_sets_untouched(const TrainConfig& c) {
  std::vector<std::string> training;
  for (const StageConfig& st : c.stages) {
    for (const std::string& n : st.dataset.set_names()) training.push_back(n);
  }
  EXPECT_EQ(training.size(), 13u);
  for (const std::string& held : c.held_out) {
    for (const std::string& t : training) EXPECT_EQ(t.find(held), std::string::npos) << held;
  }
  const std::vector<std::string> validation = c.validation.set_names();
  EXPECT_GE(validation.size(), 3u);
  for (const char* held : {"Art", "Dolls", "Baby3", "Lampshade2", "tsukuba"}) {
    EXPECT_EQ(std::count(training.begin(), training.end(), held), 0) << held;
  }
  for (const std::string& v : validation) {
    EXPECT_EQ(std::count(training.begin(), training.end(), v), 0) << v;
  }
}

TEST(TrainConfig, TheRealMiddleburyRecipesKeepTheirValidationAndTestSetsOut) {
  // Every real recipe the shipped weights are rebuilt from (configs/bundled_*.json), the ones
  // added later too.
  int recipes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(testing::source_path("configs"))) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("bundled_", 0) != 0 || entry.path().extension() != ".json") continue;
    SCOPED_TRACE(name);
    expect_held_out_sets_untouched(read_train_config(entry.path().string()));
    ++recipes;
  }
  EXPECT_GE(recipes, 13);
}

}  // namespace
}  // namespace tristereo
