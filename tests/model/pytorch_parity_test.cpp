// The C++ network against the same network written in Python (python/tristereo_reference.py)
// with Debian's torch, on weights exported by our own writer.

#include <gtest/gtest.h>

#include "io/state_dict.h"
#include "io/torch_file.h"
#include "model/kernel_path.h"
#include "model/model_test_util.h"
#include "test_util.h"

namespace tristereo {
namespace {

TEST(PyTorchParity, EveryVariantMatchesThePythonReference) {
  TRISTEREO_REQUIRE_PYTHON_TORCH();
  testing::TempDir dir;
  const int64_t maxdisp = 32;
  const double ratio = 2.0;
  const auto triple = testing::shifted_triple(64, 96, 12, 11);
  const auto left = normalize_imagenet(triple.left), middle = normalize_imagenet(triple.middle),
             right = normalize_imagenet(triple.right);

  c10::impl::GenericDict cases(c10::StringType::get(), c10::AnyType::get());
  std::string names;
  for (const auto& variant : variant_names()) {
    ModelConfig c;
    c.variant = variant;
    c.maxdisp = maxdisp;
    c.ratio = ratio;
    torch::manual_seed(21);
    TriStereoNet net(c);
    testing::randomize_for_comparison(*net, 22);
    net->eval();
    torch::NoGradGuard no_grad;
    // The reference formulation is bitwise the Python one; kernel_path_test.cpp holds the fast
    // path to it.
    net->set_kernel_path(KernelPath::kReference);
    const torch::Tensor disp = net->forward(left, middle, right)[0];
    // The comparison means something only where disparities vary.
    EXPECT_GT(disp.std().item<double>(), 0.5) << variant;
    cases.insert(std::string("disp_") + variant, disp);
    if (variant == kDefaultVariant) {
      // Hints on a third of the pixels, some wrong, NaN and negative ones among the holes.
      torch::manual_seed(23);
      torch::Tensor hints = torch::rand({1, 64, 96}) * maxdisp;
      hints.masked_fill_(torch::rand({1, 64, 96}) < 0.67, 0.0);
      hints[0][3][5] = -2.0;
      hints[0][40][17] = std::nanf("");
      const torch::Tensor guided = net->forward(left, middle, right, hints)[0];
      EXPECT_GT((guided - disp).abs().max().item<double>(), 0.5);  // the hints change it
      cases.insert(std::string("hints"), hints);
      cases.insert(std::string("disp_guided"), guided);
      // An L-shaped rig: the second view (here the same image) matched along columns.
      const torch::Tensor l_shaped =
          net->forward(left, middle, right, {}, ratio, RigLayout::kLShaped)[0];
      EXPECT_GT((l_shaped - disp).abs().max().item<double>(), 0.5);
      cases.insert(std::string("disp_l_shaped"), l_shaped);
    }
    write_state_dict(dir.file(variant + ".pt"), module_state_dict(*net));
    names += (names.empty() ? "" : ",") + variant;
  }
  cases.insert(std::string("variants"), names);
  cases.insert(std::string("maxdisp"), maxdisp);
  cases.insert(std::string("ratio"), ratio);
  cases.insert(std::string("left"), left);
  cases.insert(std::string("middle"), middle);
  cases.insert(std::string("right"), right);
  write_torch_file(dir.file("cases.pt"), cases);

  EXPECT_EQ(testing::run_python(testing::source_path("tests/python/parity_check.py") + " " +
                                dir.path().string() + " 1e-3"),
            0);
}

}  // namespace
}  // namespace tristereo
