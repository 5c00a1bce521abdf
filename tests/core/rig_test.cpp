#include "core/rig.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace tristereo {
namespace {

std::string message(const std::string& text) {
  try {
    parse_rig(text, "rig.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(Rig, ReadsTheFieldsAndCentresThePrincipalPointOnTheImage) {
  const RigGeometry r = parse_rig(
      R"({"focal_px": 400, "baseline_lm": 0.1, "baseline_lr": 0.3, "width": 640, "height": 480})",
      "rig.json");
  EXPECT_DOUBLE_EQ(r.ratio(), 3.0);
  EXPECT_DOUBLE_EQ(r.cx, 319.5);
  EXPECT_DOUBLE_EQ(r.depth(40), 400 * 0.3 / 40);
}

TEST(Rig, BadDescriptionsAreErrorsThatNameTheFileAndField) {
  EXPECT_NE(message("{").find("not valid JSON"), std::string::npos);
  EXPECT_NE(message(R"({"focal_px": 400, "baseline_lm": 0.1})").find("'baseline_lr'"),
            std::string::npos);
  EXPECT_NE(message(R"({"focal_px": 400, "baseline_lm": 0.3, "baseline_lr": 0.1, "cx": 1,
                        "cy": 1})")
                .find("at least baseline_lm"),
            std::string::npos);
  // Found by scripts/fuzz.sh: a number beyond double's range threw an exception that was not
  // an Error (and so named no file).
  EXPECT_NE(message(R"({"focal_px": 433333333E391, "baseline_lm": 0.1, "baseline_lr": 0.2})")
                .find("rig.json"),
            std::string::npos);
  // Sizes are whole pixels (a huge one would overflow the int it is kept in).
  EXPECT_NE(message(R"({"focal_px": 400, "baseline_lm": 0.1, "baseline_lr": 0.2,
                        "width": 1e30, "height": 10})")
                .find("'width'"),
            std::string::npos);
  EXPECT_NE(message(R"({"focal_px": 400, "baseline_lm": 0.1, "baseline_lr": 0.2,
                        "width": 64.5, "height": 10})")
                .find("whole number"),
            std::string::npos);
}

}  // namespace
}  // namespace tristereo
