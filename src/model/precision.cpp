#include "model/precision.h"

#include <ATen/autocast_mode.h>

#include "core/error.h"

namespace tristereo {

Precision parse_precision(const std::string& name) {
  if (name == "fp32") return Precision::kFp32;
  if (name == "bf16") return Precision::kBf16;
  if (name == "auto") return native_precision();
  throw Error("precision '" + name + "': expected fp32, bf16 or auto");
}

Precision native_precision() {
  __builtin_cpu_init();
  const bool native_bf16 =
      __builtin_cpu_supports("avx512bf16") || __builtin_cpu_supports("amx-bf16");
  return native_bf16 ? Precision::kBf16 : Precision::kFp32;
}

const char* precision_name(Precision p) { return p == Precision::kBf16 ? "bf16" : "fp32"; }

PrecisionScope::PrecisionScope(Precision precision)
    : was_enabled_(at::autocast::is_cpu_enabled()),
      was_type_(at::autocast::get_autocast_cpu_dtype()) {
  if (precision == Precision::kBf16) at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
  at::autocast::set_cpu_enabled(precision == Precision::kBf16);
}

PrecisionScope::~PrecisionScope() {
  at::autocast::set_cpu_enabled(was_enabled_);
  at::autocast::set_autocast_cpu_dtype(was_type_);
  // Casts cached for the scope's weights are dropped once autocast is off again.
  if (!was_enabled_) at::autocast::clear_cache();
}

}  // namespace tristereo
