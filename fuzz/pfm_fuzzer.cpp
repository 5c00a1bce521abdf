// libFuzzer target for our hand-written PFM parser: any bytes must give a matrix or an Error,
// never a crash, hang or out-of-bounds read.

#include <cstddef>
#include <cstdint>

#include "core/error.h"
#include "data/pfm.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const cv::Mat m = tristereo::parse_pfm(data, size, "fuzz.pfm");
    // Touch every value so that reads past the buffer would show.
    volatile double sum = cv::sum(m)[0];
    (void)sum;
  } catch (const tristereo::Error&) {
  }
  return 0;
}
