#pragma once

// The network as one of the disparity methods (infer/disparity_method.h): apart from the
// classical ones, since it needs LibTorch and they do not.

#include <memory>

#include "infer/disparity_method.h"
#include "infer/predictor.h"

namespace tristereo {

// The network behind `predictor`, shared (its networks serve one prediction at a time).
std::unique_ptr<DisparityMethod> network_method(std::shared_ptr<Predictor> predictor);

}  // namespace tristereo
