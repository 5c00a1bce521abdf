// libFuzzer target for the calibration reader (--calib, rectify, the node's ~calib: files users
// edit by hand): any bytes give a calibration that makes sense or an Error, never a crash.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "calib/calibration.h"
#include "core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const tristereo::TrinocularCalibration c = tristereo::parse_calibration(text, "fuzz.yaml");
    const tristereo::RigGeometry rig = c.rig();
    if (!(rig.focal_px > 0) || !(rig.ratio() >= 1) || !std::isfinite(rig.depth(1.0))) {
      __builtin_trap();
    }
  } catch (const tristereo::Error&) {
  }
  return 0;
}
