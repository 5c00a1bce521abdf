#include "infer/predictor_settings.h"

#include <fmt/format.h>

#include "core/error.h"

namespace tristereo {

void PredictorSettings::validate() const {
  // Named as the fields (and the Python module's arguments) are.
  if (!(confidence_radius > 0)) {
    throw Error(fmt::format("confidence_radius must be positive, not {}", confidence_radius));
  }
  if (!(estimate_radius >= 0)) {
    throw Error(
        fmt::format("estimate_radius must be 0 (off) or positive, not {}", estimate_radius));
  }
  if (!(upscale_target == 0 || (upscale_target > 0 && upscale_target <= 1))) {
    throw Error(fmt::format("upscale_target must be 0 (off) or in (0, 1], not {}", upscale_target));
  }
  if (!(max_memory_mb >= 0)) {
    throw Error(fmt::format("max_memory_mb must be 0 (what the machine has) or positive, not {}",
                            max_memory_mb));
  }
  refinement.validate();
  agreement.validate();
  hints.validate();
}

PredictorSettings PredictorSettings::network_alone(const HintOptions& hints) {
  PredictorSettings s;
  s.estimate_radius = 0;
  s.refinement = WeightedMedianOptions::off();
  s.upscale_target = 0;
  s.agreement = MatcherAgreement{0};
  s.hints = hints;
  s.veto_model = s.pair_veto_model = "none";
  return s;
}

PredictorSettings PredictorSettings::loaded() const {
  PredictorSettings s = *this;
  s.agreement.veto_model = named_veto_model(veto_model);
  s.agreement.pair_veto_model = named_pair_veto_model(pair_veto_model);
  return s;
}

}  // namespace tristereo
