// Reading the files Python's torch.save writes (io/torch_file.h, through read_weights): the
// shapes users bring, written by Debian's python3-torch.

#include "io/torch_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/error.h"
#include "io/state_dict.h"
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

std::string from_hex(const std::string& hex) {
  std::string bytes;
  for (size_t i = 0; i + 1 < hex.size(); i += 2) {
    bytes.push_back(static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  }
  return bytes;
}

// Found by fuzz/torch_file_fuzzer.cpp: a view beyond its storage ended in LibTorch's c10::Error
// (no file named); now an Error naming the file.
TEST(TorchFile, AViewBeyondItsStorageIsAnErrorNamingTheFile) {
  const TorchRecordReader records = [](const std::string&, std::vector<uint8_t>& bytes) {
    bytes.assign(8, 0);  // two floats
    return true;
  };
  // torch.save({'w': torch.ones(2)}) with the storage offset (K\x00 after Q) changed to 3.
  const std::string hex =
      "80027d7100580100000077710163746f7263682e5f7574696c730a5f72656275696c645f74656e736f725f76"
      "320a71022828580700000073746f72616765710363746f7263680a466c6f617453746f726167650a71045801"
      "000000307105580300000063707571064b02747107514b034b028571084b018571098963636f6c6c65637469"
      "6f6e730a4f726465726564446963740a710a2952710b74710c52710d732e";
  const std::string pickle = from_hex(hex);
  try {
    unpickle_torch_file(pickle.data(), pickle.size(), records, "view.pt");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("view.pt: "), std::string::npos) << e.what();
  }
}

// Found by fuzz/torch_file_fuzzer.cpp: a structure that contains itself (here a list appended to
// itself: ]q\x00h\x00a.) leaked as a shared_ptr cycle; it is an error, and nothing leaks (ASan).
TEST(TorchFile, AStructureThatContainsItselfIsAnError) {
  const std::string pickle = from_hex("80025d710068006168002e");
  const TorchRecordReader none = [](const std::string&, std::vector<uint8_t>&) { return false; };
  try {
    unpickle_torch_file(pickle.data(), pickle.size(), none, "cycle.pt");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cycle.pt: malformed pickle (a structure that contains "
                                         "itself)"),
              std::string::npos)
        << e.what();
  }
}

// A crafted weights file: a list nested 100,000 deep (EMPTY_LIST 100,000 times, then APPEND
// each into the one below) crashed the tool in the recursive destructor; an error now, whatever
// the depth, and a state dict's few levels still read.
TEST(TorchFile, APickleNestedBeyondAThousandLevelsIsAnError) {
  const TorchRecordReader none = [](const std::string&, std::vector<uint8_t>&) { return false; };
  auto nested = [](size_t depth) {
    return "\x80\x02" + std::string(depth, ']') + std::string(depth - 1, 'a') + ".";
  };
  for (size_t depth : {1001, 100000}) {
    const std::string pickle = nested(depth);
    try {
      unpickle_torch_file(pickle.data(), pickle.size(), none, "deep.pt");
      ADD_FAILURE() << "no error at depth " << depth;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("deep.pt: malformed pickle (nested more than 1000"),
                std::string::npos)
          << e.what();
    }
  }
  const std::string ok = nested(1000);
  PyValuePtr v = unpickle_torch_file(ok.data(), ok.size(), none, "ok.pt");
  for (int level = 1; level < 1000; ++level) {
    ASSERT_EQ(v->kind, PyValue::Kind::kList);
    ASSERT_EQ(v->items.size(), 1u);
    v = v->items[0];
  }
  EXPECT_TRUE(v->items.empty());
}

// Found by fuzz/torch_file_fuzzer.cpp under a small stack: tuples nested 200,000 deep (MARK
// 200,000 times, then TUPLE as often) left below None on the stack, which STOP returns. The
// result is sound, but releasing the chain left behind recursed as deep as it was nested.
TEST(TorchFile, ADeepStructureDroppedInAValidPickleIsReleasedFlat) {
  const TorchRecordReader none = [](const std::string&, std::vector<uint8_t>&) { return false; };
  const size_t depth = 200000;
  const std::string pickle = "\x80\x02" + std::string(depth, '(') + std::string(depth, 't') + "N.";
  const PyValuePtr v = unpickle_torch_file(pickle.data(), pickle.size(), none, "dropped.pt");
  EXPECT_EQ(v->kind, PyValue::Kind::kNone);
}

// Found by fuzz/torch_file_fuzzer.cpp: an empty storage (torch.zeros(0), a 0-byte record) was
// copied from a null pointer. The pickle of torch.save({'empty': torch.zeros(0), 'w':
// torch.ones(2)}), with its two records.
TEST(TorchFile, EmptyStoragesReadAsEmptyTensors) {
  const std::string hex =
      "80027d7100285805000000656d707479710163746f7263682e5f7574696c730a5f72656275696c645f74656e"
      "736f725f76320a71022828580700000073746f72616765710363746f7263680a466c6f617453746f72616765"
      "0a71045801000000307105580300000063707571064b00747107514b004b008571084b018571098963636f6c"
      "6c656374696f6e730a4f726465726564446963740a710a2952710b74710c52710d580100000077710e680228"
      "2868036804580100000031710f68064b02747110514b004b028571114b0185711289680a2952711374711452"
      "7115752e";
  const std::string pickle = from_hex(hex);
  const TorchRecordReader records = [](const std::string& record, std::vector<uint8_t>& bytes) {
    const float ones[2] = {1.f, 1.f};
    if (record == "data/0")
      bytes.clear();
    else if (record == "data/1")
      bytes.assign(reinterpret_cast<const uint8_t*>(ones),
                   reinterpret_cast<const uint8_t*>(ones) + 8);
    else
      return false;
    return true;
  };
  const PyValuePtr v = unpickle_torch_file(pickle.data(), pickle.size(), records, "empty.pt");
  ASSERT_TRUE(v->get("empty") && v->get("w"));
  EXPECT_EQ(v->get("empty")->tensor.numel(), 0);
  EXPECT_TRUE(torch::equal(v->get("w")->tensor, torch::ones({2})));
  // A storage longer than its record is an error naming the record.
  const TorchRecordReader short_records = [](const std::string&, std::vector<uint8_t>& bytes) {
    bytes.assign(4, 0);
    return true;
  };
  try {
    unpickle_torch_file(pickle.data(), pickle.size(), short_records, "short.pt");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("short.pt: tensor data record 'data/1'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tristereo
