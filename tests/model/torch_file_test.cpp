// Reading the files Python's torch.save writes (model/torch_file.h, through read_weights): the
// shapes users bring, written by Debian's python3-torch.

#include "model/torch_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/error.h"
#include "model/state_dict.h"
#include "test_util.h"

namespace tristereo {
namespace {

constexpr int64_t kMaxdisp = 32;

// Files written once per run by tests/python/make_torch_files.py.
class PythonFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!testing::python_torch_available()) return;
    dir_ = new std::string(std::filesystem::temp_directory_path() /
                           ("tristereo_pyfiles_" + std::to_string(::getpid())));
    std::filesystem::create_directories(*dir_);
    ok_ = testing::run_python(testing::source_path("tests/python/make_torch_files.py") + " " +
                              *dir_ + " " + std::to_string(kMaxdisp)) == 0;
  }
  static void TearDownTestSuite() {
    if (dir_) std::filesystem::remove_all(*dir_);
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    TRISTEREO_REQUIRE_PYTHON_TORCH();
    ASSERT_TRUE(ok_) << "make_torch_files.py failed";
  }
  static std::string file(const std::string& name) { return *dir_ + "/" + name; }

  // Compares what we read with the digest Python wrote: dtype, shape, sum and first value.
  static void expect_matches_digest(const StateDict& state, const std::string& digest_file) {
    std::ifstream in(file(digest_file));
    ASSERT_TRUE(in);
    std::map<std::string, torch::Tensor> by_key(state.begin(), state.end());
    std::string line;
    size_t rows = 0;
    while (std::getline(in, line)) {
      const auto open = line.find('['), close = line.find(']');
      std::istringstream head(line.substr(0, open)), tail(line.substr(close + 1));
      std::string key, dtype;
      head >> key >> dtype;
      double sum = 0, first = 0;
      tail >> sum >> first;
      SCOPED_TRACE(key);
      ASSERT_TRUE(by_key.count(key));
      const torch::Tensor& t = by_key[key];
      EXPECT_EQ(std::string(c10::toString(t.scalar_type())), dtype == "float32"    ? "Float"
                                                             : dtype == "float16"  ? "Half"
                                                             : dtype == "bfloat16" ? "BFloat16"
                                                             : dtype == "int64"    ? "Long"
                                                                                   : dtype);
      EXPECT_EQ(c10::str(t.sizes()), line.substr(open, close - open + 1));
      const torch::Tensor flat = t.reshape(-1).to(torch::kFloat64);
      EXPECT_NEAR(flat.sum().item<double>(), sum, 1e-9 * (1 + std::abs(sum)));
      if (flat.numel()) {
        EXPECT_EQ(flat[0].item<double>(), first);
      }
      ++rows;
    }
    EXPECT_EQ(rows, state.size());
  }

  static TriStereoNet small_net() {
    ModelConfig c;
    c.maxdisp = kMaxdisp;
    return TriStereoNet(c);
  }

  static std::string* dir_;
  static bool ok_;
};

std::string* PythonFiles::dir_ = nullptr;
bool PythonFiles::ok_ = false;

TEST_F(PythonFiles, ReadsModelStateDictOrderedDict) {
  const WeightsFile w = read_weights(file("ordered.pt"));
  EXPECT_FALSE(w.config.has_value());
  expect_matches_digest(w.state, "ordered.txt");
  TriStereoNet net = small_net();
  const LoadReport r = load_state_dict(*net, w.state);
  EXPECT_TRUE(r.complete());
  EXPECT_EQ(r.loaded.size(), module_state_dict(*net).size());
}

TEST_F(PythonFiles, ReadsPlainDictCheckpointAndDataParallelFiles) {
  const StateDict reference = read_weights(file("ordered.pt")).state;
  for (const char* name : {"plain.pt", "checkpoint.pt", "dataparallel.pt"}) {
    SCOPED_TRACE(name);
    const StateDict got = read_weights(file(name)).state;
    ASSERT_EQ(got.size(), reference.size());
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].first, reference[i].first);
      EXPECT_TRUE(torch::equal(got[i].second, reference[i].second));
    }
  }
}

TEST_F(PythonFiles, ReadsViewsSharedStoragesAndOtherDtypes) {
  const StateDict odd = read_weights(file("odd.pt")).state;
  expect_matches_digest(odd, "odd.txt");
  std::map<std::string, torch::Tensor> m(odd.begin(), odd.end());
  EXPECT_TRUE(torch::equal(m["transposed"], m["whole"].t()));
  EXPECT_TRUE(torch::equal(m["slice"], m["whole"].slice(0, 1, 3).slice(1, 2, 5)));
  EXPECT_EQ(m["int64"][2].item<int64_t>(), int64_t{3} << 40);
}

TEST_F(PythonFiles, LegacyFormatIsAClearError) {
  try {
    read_weights(file("legacy.pt"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("legacy"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("legacy.pt"), std::string::npos);
  }
}

TEST_F(PythonFiles, GwcNetCheckpointNeedsPartialLoadingAndIsReported) {
  const WeightsFile w = read_weights(file("gwcnet.pt"));
  TriStereoNet net = small_net();
  try {
    load_state_dict(*net, w.state, {}, "gwcnet.pt");
    FAIL() << "strict loading should refuse";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("dres0.0.0.weight"), std::string::npos) << msg;
    EXPECT_NE(msg.find("[32, 52, 3, 3, 3]"), std::string::npos) << msg;
    EXPECT_NE(msg.find("[32, 40, 3, 3, 3]"), std::string::npos) << msg;
  }
  const LoadReport r = load_state_dict(*net, w.state, LoadOptions{true}, "gwcnet.pt");
  EXPECT_FALSE(r.complete());
  EXPECT_EQ(r.unexpected,
            (std::vector<std::string>{"dres3.conv1.0.0.weight", "classif2.2.weight"}));
  ASSERT_EQ(r.mismatched.size(), 1u);
  EXPECT_EQ(r.mismatched[0], "dres0.0.0.weight: [32, 52, 3, 3, 3] vs [32, 40, 3, 3, 3]");
  EXPECT_EQ(r.missing.size(), 12u);  // ga.narrow.* and ga.wide.*
  for (const auto& k : r.missing) EXPECT_EQ(k.rfind("ga.", 0), 0u) << k;
  EXPECT_EQ(r.loaded.size(), module_state_dict(*net).size() - 12u - 1u);
  EXPECT_NE(r.summary().find("classif2.2.weight"), std::string::npos);
  // What loaded holds the file's values.
  std::map<std::string, torch::Tensor> file_state(w.state.begin(), w.state.end());
  for (const auto& [k, t] : module_state_dict(*net)) {
    if (k.rfind("feature_extraction.layer3", 0) == 0) {
      EXPECT_TRUE(torch::equal(t, file_state[k])) << k;
    }
  }
}

TEST_F(PythonFiles, ExportRoundTripsThroughPythonUnchanged) {
  testing::TempDir dir;
  torch::manual_seed(4);
  TriStereoNet net = small_net();
  const StateDict original = module_state_dict(*net);
  write_state_dict(dir.file("ours.pt"), original);
  ASSERT_EQ(testing::run_python(testing::source_path("tests/python/roundtrip_check.py") + " " +
                                dir.file("ours.pt") + " " + dir.file("back.pt") + " " +
                                std::to_string(kMaxdisp)),
            0);
  const StateDict back = read_weights(dir.file("back.pt")).state;
  ASSERT_EQ(back.size(), original.size());
  for (size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].first, original[i].first);
    EXPECT_TRUE(torch::equal(back[i].second, original[i].second)) << back[i].first;
  }
}

}  // namespace
}  // namespace tristereo
