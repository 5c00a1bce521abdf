#include "run/frame_prediction.h"

#include "core/error.h"

namespace tristereo {

FramePrediction predict_frame(DisparityMethod& method, Sample& sample, const RigGeometry* rig,
                              const std::string& rig_name, double ratio, double min_confidence,
                              StreamRangeSeed* seed) {
  if (rig) rig->check_image(sample.left.cols, sample.left.rows, rig_name);
  sample.rig_ratio = rig ? rig->ratio() : ratio;
  if (seed) seed->limit(sample);
  FramePrediction p;
  p.disparity = method.predict(sample, &p.times, &p.confidence);
  if (seed) seed->remember(p.disparity);
  if (min_confidence > 0) {
    if (p.confidence.empty()) {
      throw Error("infer: --min-confidence needs a method with a confidence (net, tri-sgm)");
    }
    p.disparity.setTo(0, p.confidence < min_confidence);
  }
  return p;
}

}  // namespace tristereo
