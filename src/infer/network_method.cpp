#include "infer/network_method.h"

#include "core/error.h"

namespace tristereo {

namespace {

class NetworkMethod : public DisparityMethod {
 public:
  explicit NetworkMethod(std::shared_ptr<Predictor> predictor)
      : DisparityMethod(MethodKind::kNet, "net", "network",
                        static_cast<double>(predictor->net().config().maxdisp)),
        predictor_(std::move(predictor)) {}
  cv::Mat predict(const Sample& s, PredictTimes* t, cv::Mat* confidence) override {
    if (s.multi_view()) {
      throw Error(s.id +
                  ": the network matches an in-line or an L-shaped triple; a rig of K views runs "
                  "tri-sgm");
    }
    return predictor_->predict(s, t, confidence);
  }

 private:
  std::shared_ptr<Predictor> predictor_;
};

}  // namespace

std::unique_ptr<DisparityMethod> network_method(std::shared_ptr<Predictor> predictor) {
  return std::make_unique<NetworkMethod>(std::move(predictor));
}

}  // namespace tristereo
