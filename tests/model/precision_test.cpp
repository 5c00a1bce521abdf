#include "model/precision.h"

#include <gtest/gtest.h>

#include <ATen/autocast_mode.h>
#include <torch/torch.h>

#include "core/error.h"

namespace tristereo {
namespace {

TEST(Precision, Names) {
  EXPECT_EQ(parse_precision("fp32"), Precision::kFp32);
  EXPECT_EQ(parse_precision("bf16"), Precision::kBf16);
  EXPECT_EQ(parse_precision("auto"), native_precision());
  EXPECT_STREQ(precision_name(Precision::kBf16), "bf16");
  EXPECT_THROW(parse_precision("fp16"), Error);
}

TEST(Precision, ScopesRunTheirPrecisionAndRestoreWhatTheyFound) {
  const torch::Tensor a = torch::rand({8, 8}), b = torch::rand({8, 8});
  ASSERT_FALSE(at::autocast::is_cpu_enabled());
  {
    PrecisionScope bf16(Precision::kBf16);
    EXPECT_EQ(torch::mm(a, b).scalar_type(), torch::kBFloat16);
    {
      PrecisionScope fp32(Precision::kFp32);  // an fp32 region inside a bf16 one
      EXPECT_EQ(torch::mm(a, b).scalar_type(), torch::kFloat32);
    }
    EXPECT_EQ(torch::mm(a, b).scalar_type(), torch::kBFloat16);  // restored, not switched off
  }
  EXPECT_FALSE(at::autocast::is_cpu_enabled());
  EXPECT_EQ(torch::mm(a, b).scalar_type(), torch::kFloat32);
}

}  // namespace
}  // namespace tristereo
