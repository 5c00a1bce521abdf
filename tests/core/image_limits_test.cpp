#include "core/image_limits.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"

namespace tristereo {
namespace {

TEST(ImageLimits, EachSideUpToOpenCvsSixteenBitCoordinates) {
  EXPECT_NO_THROW(check_image_side(kMaxImageSide, 1, "views"));
  EXPECT_NO_THROW(check_image_side(1, kMaxImageSide, "views"));
  for (const auto& [w, h] : {std::pair{kMaxImageSide + 1, 7}, std::pair{7, kMaxImageSide + 1},
                             std::pair{0, 7}, std::pair{7, -1}}) {
    try {
      check_image_side(w, h, "views");
      FAIL() << w << "x" << h << " passed";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("views: " + std::to_string(w) + "x" + std::to_string(h) +
                                           " pixels; each side must lie in "
                                           "[1, 32767]"),
                std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace tristereo
