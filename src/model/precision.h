#pragma once

// The arithmetic a network runs in: one type for every command and the trainer, and the scope
// that applies it.

#include <string>

#include <ATen/ATen.h>

namespace tristereo {

enum class Precision { kFp32, kBf16 };

// fp32 | bf16 | auto (bf16 where the CPU computes bf16 natively, else fp32); throws Error naming
// the value otherwise.
Precision parse_precision(const std::string& name);
// bf16 on CPUs with AVX512-BF16 or AMX (oneDNN's native bf16 kernels), fp32 elsewhere, where bf16
// would be emulated and slower. bf16's accuracy cost is tested (predictor_test.cpp).
Precision native_precision();
const char* precision_name(Precision p);

// Runs the scope in `precision`: bf16 is CPU autocast (oneDNN), weights staying fp32; fp32 turns
// autocast off. The state found on entry (on or off, its type) is restored on exit, so scopes
// nest.
class PrecisionScope {
 public:
  explicit PrecisionScope(Precision precision);
  ~PrecisionScope();
  PrecisionScope(const PrecisionScope&) = delete;
  PrecisionScope& operator=(const PrecisionScope&) = delete;

 private:
  bool was_enabled_;
  at::ScalarType was_type_;
};

}  // namespace tristereo
