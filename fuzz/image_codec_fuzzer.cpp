// libFuzzer target for the image decoders (data/image_codec.h): our PGM/PPM parser and our use of
// libpng and libjpeg (their errors through longjmp, the transforms, the size checks). Any bytes
// must give an image or an Error, never a crash, hang or out-of-bounds access.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/error.h"
#include "data/image_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const cv::Mat m = tristereo::decode_image(std::vector<uint8_t>(data, data + size), "fuzz");
    // Touch every value so that rows left unwritten or out of bounds would show.
    volatile double sum = cv::sum(m)[0];
    (void)sum;
  } catch (const tristereo::Error&) {
  }
  return 0;
}
