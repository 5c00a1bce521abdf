#include "core/rig.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "test_util.h"

namespace tristereo {
namespace {

std::string message(const std::string& text) {
  return testing::thrown_message([&] { parse_rig(text, "rig.json"); });
}

TEST(Rig, ReadsTheFieldsAndCentresThePrincipalPointOnTheImage) {
  const RigGeometry r = parse_rig(
      R"({"focal_px": 400, "baseline_lm": 0.1, "baseline_lr": 0.3, "width": 640, "height": 480})",
      "rig.json");
  EXPECT_DOUBLE_EQ(r.ratio(), 3.0);
  EXPECT_DOUBLE_EQ(r.cx, 319.5);
  EXPECT_DOUBLE_EQ(r.depth(40), 400 * 0.3 / 40);
  // A pixel 100 px right of and 20 px above the principal point, at 3 m: the pinhole's ray.
  const RigGeometry::Point p = r.point(419.5, 219.5, 40);
  EXPECT_DOUBLE_EQ(p.z, 3.0);
  EXPECT_DOUBLE_EQ(p.x, 100 * 3.0 / 400);
  EXPECT_DOUBLE_EQ(p.y, -20 * 3.0 / 400);
  EXPECT_EQ(r.point(10, 10, 0).z, 0.0);
}

TEST(Rig, AnLShapedRigHasATopCameraAndAnyRatio) {
  const RigGeometry r = parse_rig(R"({"layout": "l-shaped", "focal_px": 400, "baseline_lt": 0.5,
                                      "baseline_lr": 0.2, "width": 64, "height": 48})",
                                  "rig.json");
  EXPECT_EQ(r.layout, RigLayout::kLShaped);
  EXPECT_DOUBLE_EQ(r.ratio(), 0.4);  // Top farther than Right
  EXPECT_DOUBLE_EQ(r.depth(40), 400 * 0.2 / 40);
  // Written and read back the same.
  const RigGeometry back = parse_rig(rig_json(r), "back.json");
  EXPECT_EQ(back.layout, RigLayout::kLShaped);
  EXPECT_DOUBLE_EQ(back.baseline_lt, 0.5);
  EXPECT_EQ(rig_json(back), rig_json(r));
  EXPECT_EQ(rig_json(parse_rig(R"({"focal_px": 4, "baseline_lm": 1, "baseline_lr": 2, "cx": 1,
                                   "cy": 1})",
                               "a.json"))
                .find("layout"),
            std::string::npos);
  EXPECT_NE(message(R"({"layout": "l-shaped", "focal_px": 400, "baseline_lr": 0.2, "cx": 1,
                        "cy": 1})")
                .find("lacks 'baseline_lt'"),
            std::string::npos);
  EXPECT_NE(message(R"({"layout": "l-shaped", "focal_px": 400, "baseline_lt": 0, "baseline_lr": 0.2,
                        "cx": 1, "cy": 1})")
                .find("'baseline_lt' must be a positive number"),
            std::string::npos);
  EXPECT_NE(message(R"({"layout": "l-shaped", "focal_px": 400, "baseline_lm": 0.1,
                        "baseline_lt": 0.1, "baseline_lr": 0.2, "cx": 1, "cy": 1})")
                .find("has no Middle camera"),
            std::string::npos);
  EXPECT_NE(message(R"({"focal_px": 400, "baseline_lm": 0.1, "baseline_lt": 0.1,
                        "baseline_lr": 0.2, "cx": 1, "cy": 1})")
                .find("'baseline_lt' (a Top camera's vertical baseline) belongs to an L-shaped"),
            std::string::npos);
  EXPECT_NE(message(R"({"layout": "cross", "focal_px": 400, "baseline_lr": 0.2, "cx": 1,
                        "cy": 1})")
                .find("rig.json: rig layout 'cross': expected inline or l-shaped"),
            std::string::npos);
}

TEST(Rig, ARigOfKViewsPlacesEachViewOnARowOrAColumnOfLeft) {
  // Middlebury's seven views with view 3 as Left: four to its right, two to its left, and a
  // cross's camera above.
  const RigGeometry r = parse_rig(R"({"focal_px": 400, "baseline_lr": 0.16, "cx": 1, "cy": 1,
      "views": [{"x": 0.16}, {"x": 0.08}, {"x": -0.08}, {"y": -0.04}]})",
                                  "rig.json");
  ASSERT_EQ(r.views.size(), 4u);
  EXPECT_DOUBLE_EQ(r.views[2].x, -0.08);
  EXPECT_DOUBLE_EQ(r.views[3].y, -0.04);
  EXPECT_DOUBLE_EQ(r.views[3].x, 0);
  EXPECT_DOUBLE_EQ(r.ratio(), 1.0);  // no Middle: the ratio is 1, unused
  const RigGeometry back = parse_rig(rig_json(r), "back.json");
  EXPECT_EQ(rig_json(back), rig_json(r));
  ASSERT_EQ(back.views.size(), 4u);
  EXPECT_DOUBLE_EQ(back.views[3].y, -0.04);
  const std::string base = R"({"focal_px": 400, "baseline_lr": 0.16, "cx": 1, "cy": 1, "views": )";
  EXPECT_NE(message(base + "[]}").find("'views' must be a non-empty array"), std::string::npos);
  EXPECT_NE(message(base + R"([{"x": 0.1}, {"x": 0.1, "y": 0.1}]})").find("'views[1]' must be"),
            std::string::npos);
  EXPECT_NE(message(base + R"([{"z": 0.1}]})").find("'views[0]' must be"), std::string::npos);
  EXPECT_NE(message(base + R"([{"x": "far"}]})").find("'views[0]' must be"), std::string::npos);
  EXPECT_NE(message(base + R"([{"y": 0}]})").find("'views[0]' lies 0 m from Left"),
            std::string::npos);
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
  // A misspelt key is named (it used to be ignored, the value it meant left at its default).
  EXPECT_NE(message(R"({"focal_px": 400, "baseline_lm": 0.1, "baseline_lr": 0.2, "cx": 5,
                        "cy": 5, "focal": 300})")
                .find("rig.json: unknown rig field 'focal'"),
            std::string::npos);
  EXPECT_NE(message("[1, 2]").find("a JSON object"), std::string::npos);
  // A key given twice (the parser would keep the last), and values no rig has.
  EXPECT_NE(message(R"({"focal_px": 400, "baseline_lm": 0.1, "baseline_lr": 0.2, "cx": 5,
                        "cy": 5, "focal_px": 300})")
                .find("rig.json: the key \"focal_px\" is given twice"),
            std::string::npos);
  EXPECT_NE(message(R"({"focal_px": 1e300, "baseline_lm": 0.1, "baseline_lr": 0.2, "cx": 5,
                        "cy": 5})")
                .find("'focal_px' must be a positive number up to 1e+06 px"),
            std::string::npos);
  EXPECT_NE(message(R"({"focal_px": 400, "baseline_lm": 0.1, "baseline_lr": 5000, "cx": 5,
                        "cy": 5})")
                .find("'baseline_lr' must be a positive number up to 1000 m"),
            std::string::npos);
  // A principal point outside the image it gives.
  EXPECT_NE(message(R"({"focal_px": 400, "baseline_lm": 0.1, "baseline_lr": 0.2, "width": 640,
                        "height": 480, "cx": 1e6})")
                .find("'cx' (1000000.000000) lies outside the image's 640 columns"),
            std::string::npos);
}

TEST(Rig, ImagesOfAnotherSizeThanTheRigsAreRefused) {
  const RigGeometry r = parse_rig(
      R"({"focal_px": 400, "baseline_lm": 0.1, "baseline_lr": 0.3, "width": 640, "height": 480})",
      "rig.json");
  EXPECT_NO_THROW(r.check_image(640, 480, "rig.json"));
  try {
    r.check_image(320, 240, "rig.json");
    FAIL() << "a 320x240 image passed a 640x480 rig";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the rig is for 640x480 images, these are 320x240"),
              std::string::npos)
        << e.what();
  }
  // Without a size, the principal point must still fall inside the images.
  const RigGeometry no_size = parse_rig(
      R"({"focal_px": 400, "baseline_lm": 0.1, "baseline_lr": 0.3, "cx": 500, "cy": 100})",
      "rig.json");
  EXPECT_THROW(no_size.check_image(320, 240, "rig.json"), Error);
  EXPECT_NO_THROW(no_size.check_image(640, 240, "rig.json"));
}

}  // namespace
}  // namespace tristereo
