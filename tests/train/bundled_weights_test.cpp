// configs/bundled_weights.tsv, the list scripts/train_bundled_weights.sh rebuilds data/weights/
// from: every row's recipe or script exists and its recipe parses, every hand-over names an
// earlier row, and the rows ship every file of data/weights/ once and nothing else.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"
#include "train/train_config.h"

namespace tristereo {
namespace {

struct Row {
  std::string name, kind, source, seed, steps, precision, from, take, ships, env;
  int line = 0;
};

std::vector<Row> read_manifest(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::vector<Row> rows;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (text.empty() || text[0] == '#') continue;
    std::istringstream words(text);
    Row r;
    r.line = line;
    words >> r.name >> r.kind >> r.source >> r.seed >> r.steps >> r.precision >> r.from >> r.take >>
        r.ships >> r.env;
    std::string more;
    EXPECT_FALSE(words.fail()) << path << ":" << line << ": fewer than 10 columns";
    EXPECT_FALSE(words >> more) << path << ":" << line << ": more than 10 columns";
    rows.push_back(r);
  }
  return rows;
}

bool is_count(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

TEST(BundledWeights, EveryRowNamesWhatExistsAndTheRowsShipEveryBundledFileOnce) {
  const std::vector<Row> rows = read_manifest(testing::source_path("configs/bundled_weights.tsv"));
  ASSERT_GE(rows.size(), 10u);
  std::map<std::string, std::string> kind_of;  // the rows before the current one
  std::multiset<std::string> shipped;
  for (const Row& r : rows) {
    SCOPED_TRACE("configs/bundled_weights.tsv:" + std::to_string(r.line) + " " + r.name);
    EXPECT_EQ(kind_of.count(r.name), 0u) << "a second row of that name";
    EXPECT_TRUE(r.seed == "-" || is_count(r.seed)) << r.seed;
    EXPECT_TRUE(r.steps == "-" || (is_count(r.steps) && r.steps != "0")) << r.steps;
    EXPECT_TRUE(r.precision == "-" || r.precision == "fp32" || r.precision == "bf16" ||
                r.precision == "auto")
        << r.precision;
    if (r.kind == "network") {
      const std::string recipe = testing::source_path("configs/" + r.source + ".json");
      ASSERT_TRUE(std::filesystem::exists(recipe)) << recipe;
      EXPECT_NO_THROW(read_train_config(recipe));
      EXPECT_TRUE(r.from == "-" || kind_of[r.from] == "network") << "from " << r.from;
      EXPECT_TRUE(r.take == "best" || r.take == "trained") << r.take;
      EXPECT_EQ(r.env, "-");
    } else {
      ASSERT_TRUE(r.kind == "cost" || r.kind == "candidates" || r.kind == "veto") << r.kind;
      EXPECT_TRUE(std::filesystem::exists(testing::source_path("scripts/" + r.source + ".py")))
          << r.source;
      EXPECT_EQ(r.take, "-");
      if (r.kind == "candidates") {
        const size_t comma = r.from.find(',');
        ASSERT_NE(comma, std::string::npos) << "from: the triple and the pair weights";
        EXPECT_EQ(kind_of[r.from.substr(0, comma)], "network") << r.from;
        EXPECT_EQ(kind_of[r.from.substr(comma + 1)], "network") << r.from;
      } else if (r.kind == "veto") {
        EXPECT_EQ(kind_of[r.from], "candidates") << r.from;
      } else {
        EXPECT_EQ(r.from, "-");
      }
    }
    if (r.ships != "-") shipped.insert(r.ships);
    kind_of[r.name] = r.kind;
  }
  std::multiset<std::string> bundled;
  for (const auto& e : std::filesystem::directory_iterator(testing::source_path("data/weights"))) {
    bundled.insert(e.path().filename().string());
  }
  EXPECT_EQ(shipped, bundled);
}

}  // namespace
}  // namespace tristereo
