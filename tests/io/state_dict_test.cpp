#include "io/state_dict.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <iterator>

#include <cmath>
#include <functional>

#include <fstream>
#include <sstream>

#include "core/error.h"
#include "io/torch_file.h"
#include "test_util.h"

namespace tristereo {
namespace {

// fp16 checkpoints: what float16 holds is stored so; a tensor beyond its range stays float32,
// never infinite (the loader refuses those).
TEST(StateDict, HalfCheckpointsKeepWhatHalfCannotHoldInFloat) {
  testing::TempDir dir;
  ModelConfig c;
  c.maxdisp = 48;
  torch::manual_seed(3);
  TriStereoNet net(c);
  const auto state = module_state_dict(*net);
  auto var = std::find_if(state.begin(), state.end(), [](const auto& kv) {
    return kv.first.find("running_var") != std::string::npos;
  });
  ASSERT_NE(var, state.end());
  {
    torch::NoGradGuard no_grad;
    var->second.fill_(214061.5);
  }
  write_checkpoint(dir.file("half.pt"), *net, /*half=*/true);
  TriStereoNet back = load_network(dir.file("half.pt"), ModelConfig{}, {}, nullptr);
  for (const auto& [key, tensor] : module_state_dict(*back)) {
    if (key == var->first) {
      EXPECT_TRUE(torch::equal(tensor, var->second)) << key;
    } else if (tensor.is_floating_point()) {
      EXPECT_TRUE(torch::isfinite(tensor).all().item<bool>()) << key;
    }
  }
}

TEST(StateDict, CheckpointKeepsConfigAndWeights) {
  testing::TempDir dir;
  ModelConfig c;
  c.variant = "cost_cat";
  c.maxdisp = 48;
  c.ratio = 2.5;
  torch::manual_seed(9);
  TriStereoNet net(c);
  write_checkpoint(dir.file("ckpt.pt"), *net);
  // No temporary beside it: the folder holds the file alone.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                          std::filesystem::directory_iterator{}),
            1);
  LoadReport report;
  TriStereoNet back = load_network(dir.file("ckpt.pt"), ModelConfig{}, {}, &report);
  EXPECT_TRUE(report.complete());
  EXPECT_EQ(back->config().variant, "cost_cat");
  EXPECT_EQ(back->config().maxdisp, 48);
  EXPECT_DOUBLE_EQ(back->config().ratio, 2.5);
  const auto a = module_state_dict(*net), b = module_state_dict(*back);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::equal(a[i].second, b[i].second));
}

TEST(StateDict, OrderFollowsPyTorchParametersThenBuffersPerModule) {
  TriStereoNet net{ModelConfig{}};
  const auto s = module_state_dict(*net);
  EXPECT_EQ(s[0].first, "feature_extraction.firstconv.0.0.weight");
  EXPECT_EQ(s[1].first, "feature_extraction.firstconv.0.1.weight");
  EXPECT_EQ(s[3].first, "feature_extraction.firstconv.0.1.running_mean");
  EXPECT_EQ(s[5].first, "feature_extraction.firstconv.0.1.num_batches_tracked");
}

TEST(StateDict, BadFilesAreClearErrors) {
  testing::TempDir dir;
  auto expect_error = [](const std::string& path, const std::string& needle) {
    try {
      read_weights(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  expect_error(dir.file("absent.pt"), "cannot open");
  std::ofstream(dir.file("text.pt")) << "not a checkpoint";
  expect_error(dir.file("text.pt"), "not a zip");
  // A real file cut in half.
  torch::manual_seed(1);
  TriStereoNet net{ModelConfig{}};
  write_state_dict(dir.file("full.pt"), module_state_dict(*net));
  const auto size = std::filesystem::file_size(dir.file("full.pt"));
  std::filesystem::copy_file(dir.file("full.pt"), dir.file("cut.pt"));
  std::filesystem::resize_file(dir.file("cut.pt"), size / 2);
  expect_error(dir.file("cut.pt"), "cut.pt");
  // A dict whose entries are not tensors.
  c10::impl::GenericDict d(c10::StringType::get(), c10::AnyType::get());
  d.insert(std::string("lr"), 0.001);
  write_torch_file(dir.file("notensors.pt"), d);
  expect_error(dir.file("notensors.pt"), "'lr'");
  // A checkpoint of a later format version is refused, not misread.
  ModelConfig small;
  small.maxdisp = 32;
  TriStereoNet tiny(small);
  c10::impl::GenericDict later = checkpoint_dict(*tiny);
  later.insert_or_assign(std::string("version"), int64_t{2});
  write_torch_file(dir.file("later.pt"), later);
  expect_error(dir.file("later.pt"), "format version 2");
  EXPECT_EQ(later.erase(std::string("version")), 1u);
  write_torch_file(dir.file("unversioned.pt"), later);
  expect_error(dir.file("unversioned.pt"), "'version'");
}

TEST(StateDict, UnknownKeyIsRefusedUnlessPartial) {
  TriStereoNet net{ModelConfig{}};
  StateDict s = module_state_dict(*net);
  s.emplace_back("extra.weight", torch::zeros({2}));
  EXPECT_THROW(load_state_dict(*net, s), Error);
  const auto r = load_state_dict(*net, s, LoadOptions{true});
  EXPECT_EQ(r.unexpected, std::vector<std::string>{"extra.weight"});
  s.pop_back();
  s.pop_back();  // drop classif1.2.weight
  EXPECT_THROW(load_state_dict(*net, s), Error);
}

// Weights a network cannot run on (a crafted or corrupted file): NaN, infinite, or integers where
// the model has floating-point values; each an error naming the file and the key.
TEST(StateDict, NonFiniteOrIntegerWeightsAreErrorsNamingTheKey) {
  TriStereoNet net{ModelConfig{}};
  auto message = [&](const std::function<void(StateDict&)>& spoil) {
    StateDict s = module_state_dict(*net);
    for (auto& [key, tensor] : s) tensor = tensor.clone();
    spoil(s);
    try {
      load_state_dict(*net, s, LoadOptions{}, "bad.pt");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string key = module_state_dict(*net).front().first;
  EXPECT_EQ(message([](StateDict& s) { s.front().second[0].fill_(NAN); }),
            "bad.pt: '" + key + "' holds NaN or infinite values");
  EXPECT_EQ(message([](StateDict& s) { s[1].second.view(-1)[0] = INFINITY; }).find("bad.pt: '"),
            0u);
  EXPECT_NE(message([](StateDict& s) {
              s.front().second = s.front().second.to(torch::kInt64);
            }).find("holds Long values where the model has floating-point ones"),
            std::string::npos);
  EXPECT_EQ(message([](StateDict&) {}), "no error");  // the buffers' int64 counters are fine
}

}  // namespace
}  // namespace tristereo
