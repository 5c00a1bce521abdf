// The fast kernel path (the default) against the reference formulation, the oracle: exact in
// double precision for every variant, at inference and through a training step; within float
// rounding in single precision. The choice is the module tree's.

#include "model/kernel_path.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "data/batch.h"
#include "data/image_io.h"
#include "io/state_dict.h"
#include "model/model_test_util.h"
#include "test_util.h"

namespace tristereo {
namespace {

const auto kTriple = testing::shifted_triple(32, 64, 6, 33);

TriStereoNet calibrated_net(const std::string& variant) {
  ModelConfig c;
  c.variant = variant;
  c.maxdisp = 16;
  torch::manual_seed(31);
  TriStereoNet net(c);
  net->set_kernel_path(KernelPath::kReference);
  testing::calibrate_batch_norm(*net, kTriple.left, kTriple.middle, kTriple.right);
  return net;
}

torch::Tensor predict_with(TriStereoNet& net, KernelPath path, torch::Dtype dtype,
                           RigLayout layout = RigLayout::kInline) {
  net->set_kernel_path(path);
  net->to(dtype);
  torch::Tensor d = net->predict(kTriple.left.to(dtype), kTriple.middle.to(dtype),
                                 kTriple.right.to(dtype), 0, {}, 0, layout);
  net->to(torch::kFloat32);
  return d.to(torch::kFloat64);
}

double max_abs(const torch::Tensor& t) { return t.abs().max().item<double>(); }

TEST(KernelPath, IsCarriedByEveryDualModuleOfTheNetwork) {
  ModelConfig c;
  c.maxdisp = 16;
  TriStereoNet a(c), b(c);
  a->set_kernel_path(KernelPath::kReference);
  int64_t dual = 0;
  for (const auto& m : a->modules()) {
    if (const auto* d = dynamic_cast<const DualKernel*>(m.get())) {
      ++dual;
      EXPECT_EQ(d->kernel_path(), KernelPath::kReference);
    }
  }
  EXPECT_GT(dual, 50);  // every conv-bn block, the feature extractor, the classifiers
  // Another network keeps its own choice: there is no process-wide switch.
  EXPECT_EQ(b->kernel_path(), KernelPath::kFast);
  EXPECT_EQ(parse_kernel_path("reference"), KernelPath::kReference);
  EXPECT_EQ(std::string(kernel_path_name(parse_kernel_path("fast"))), "fast");
  EXPECT_THROW(parse_kernel_path("quick"), Error);
}

TEST(KernelPath, FastInferenceIsExactForEveryVariant) {
  for (const auto& variant : variant_names()) {
    TriStereoNet net = calibrated_net(variant);
    const auto exact = predict_with(net, KernelPath::kReference, torch::kFloat64);
    ASSERT_GT(exact.std().item<double>(), 1.0) << variant;      // disparities vary: a real test
    ASSERT_GT(max_abs(exact - exact.round()), 0.1) << variant;  // and are not argmax levels
    EXPECT_LT(max_abs(predict_with(net, KernelPath::kFast, torch::kFloat64) - exact), 1e-8)
        << variant;
    // In float both formulations round; the fast one must not round worse than the reference.
    const double ref_err =
        max_abs(predict_with(net, KernelPath::kReference, torch::kFloat32) - exact);
    const double fast_err = max_abs(predict_with(net, KernelPath::kFast, torch::kFloat32) - exact);
    EXPECT_LT(fast_err, 1e-3 + ref_err) << variant << ": reference's float error " << ref_err;
  }
}

TEST(KernelPath, FastInferenceIsExactForAnLShapedRig) {
  TriStereoNet net = calibrated_net(kDefaultVariant);
  const auto exact =
      predict_with(net, KernelPath::kReference, torch::kFloat64, RigLayout::kLShaped);
  ASSERT_GT(exact.std().item<double>(), 1.0);
  EXPECT_LT(
      max_abs(predict_with(net, KernelPath::kFast, torch::kFloat64, RigLayout::kLShaped) - exact),
      1e-8);
  const double ref_err = max_abs(
      predict_with(net, KernelPath::kReference, torch::kFloat32, RigLayout::kLShaped) - exact);
  const double fast_err =
      max_abs(predict_with(net, KernelPath::kFast, torch::kFloat32, RigLayout::kLShaped) - exact);
  EXPECT_LT(fast_err, 1e-3 + ref_err) << "reference's float error " << ref_err;
}

TEST(KernelPath, FastTrainingStepIsExact) {
  // Batch 2 so that training-mode batch norm and the planar layouts see more than one image.
  const auto two = [](const torch::Tensor& t) {
    return torch::cat({t, t.flip(3)}).to(torch::kFloat64);
  };
  const auto l = normalize_imagenet(two(kTriple.left)), m = normalize_imagenet(two(kTriple.middle)),
             r = normalize_imagenet(two(kTriple.right));
  for (const std::string variant : {"pre_hg_ga", "cost_top", "hg_avg"}) {
    std::vector<std::vector<torch::Tensor>> grads;
    for (const KernelPath path : {KernelPath::kReference, KernelPath::kFast}) {
      TriStereoNet net = calibrated_net(variant);
      net->to(torch::kFloat64);
      net->train();
      net->set_kernel_path(path);
      const auto outs = net->forward(l, m, r);
      const torch::Tensor loss =
          0.5 * outs[0].pow(2).mean() + outs[1].mul(outs[1].detach().sin()).mean();
      loss.backward();
      std::vector<torch::Tensor> g;
      for (const auto& p : net->parameters()) g.push_back(p.grad().clone());
      grads.push_back(g);
    }
    ASSERT_EQ(grads[0].size(), grads[1].size());
    for (size_t i = 0; i < grads[0].size(); ++i) {
      const double scale = std::max(max_abs(grads[0][i]), 1e-12);
      EXPECT_LT(max_abs(grads[1][i] - grads[0][i]) / scale, 1e-8) << variant << " parameter " << i;
    }
  }
}

TEST(KernelPath, BundledWeightsFastEqualsReferenceInFloat) {
  LoadReport report;
  TriStereoNet net = load_network(testing::source_path("data/weights/tristereo_small_cpu.pt"),
                                  ModelConfig{}, LoadOptions{}, &report);
  auto view = [](const std::string& name) {
    return image_to_tensor(read_image(testing::source_path("data/demo/synthetic/" + name)))
        .unsqueeze(0)
        .narrow(2, 0, 96)
        .narrow(3, 0, 192);
  };
  const auto l = view("left.png"), m = view("middle.png"), r = view("right.png");
  const torch::Tensor fast = net->predict(l, m, r);  // the default
  net->set_kernel_path(KernelPath::kReference);
  const torch::Tensor reference = net->predict(l, m, r);
  EXPECT_LT(max_abs(fast - reference), 1e-3);
}

}  // namespace
}  // namespace tristereo
