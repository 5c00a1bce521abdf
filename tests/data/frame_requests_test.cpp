#include "data/frame_requests.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "core/error.h"
#include "test_util.h"

namespace tristereo {
namespace {

// The message of the Error that parsing `line` throws ("" when it throws none).
std::string error_of(const std::string& line) {
  return testing::thrown_message([&] { parse_frame_request(line, "stdin", 7, 0); });
}

TEST(FrameRequests, PathsSplitOnSpacesOrTabsAndTwoMakeAPair) {
  std::optional<FrameRequest> r = parse_frame_request("a/l.png  a/m.png a/r.png\r", "stdin", 1, 4);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->id, "000004");
  EXPECT_EQ(r->left, "a/l.png");
  EXPECT_EQ(r->middle, "a/m.png");
  EXPECT_EQ(r->right, "a/r.png");
  r = parse_frame_request("my left.png\tmy right.png", "stdin", 2, 12);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->left, "my left.png");
  EXPECT_TRUE(r->middle.empty());
  EXPECT_EQ(r->right, "my right.png");
  EXPECT_EQ(r->id, "000012");
}

TEST(FrameRequests, AJsonObjectNamesItsViewsAndItsId) {
  const std::optional<FrameRequest> r = parse_frame_request(
      R"(  {"right": "r 1.png", "left": "l.png", "id": "cam_17"})", "stdin", 1, 0);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->id, "cam_17");
  EXPECT_EQ(r->left, "l.png");
  EXPECT_TRUE(r->middle.empty());
  EXPECT_EQ(r->right, "r 1.png");
}

TEST(FrameRequests, AJsonObjectMayNameAnLShapedRigsTopView) {
  const std::optional<FrameRequest> r =
      parse_frame_request(R"({"left": "l.png", "top": "t.png", "right": "r.png"})", "stdin", 3, 2);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->top, "t.png");
  EXPECT_TRUE(r->middle.empty());
  std::string m;
  try {
    parse_frame_request(R"({"left": "l", "middle": "m", "top": "t", "right": "r"})", "stdin", 4, 3);
  } catch (const Error& e) {
    m = e.what();
  }
  EXPECT_NE(m.find("stdin:4: \"middle\" is an in-line rig's view, \"top\" an L-shaped rig's"),
            std::string::npos)
      << m;
}

TEST(FrameRequests, BlankAndCommentLinesAreSkipped) {
  EXPECT_FALSE(parse_frame_request("", "stdin", 1, 0));
  EXPECT_FALSE(parse_frame_request(" \t\r", "stdin", 1, 0));
  EXPECT_FALSE(parse_frame_request("  # l.png r.png", "stdin", 1, 0));
}

TEST(FrameRequests, BadLinesAreErrorsNamingTheLineAndWhatWasExpected) {
  EXPECT_NE(error_of("only_one.png").find("stdin:7: 1 path(s); expected LEFT [MIDDLE] RIGHT"),
            std::string::npos);
  EXPECT_NE(error_of("a b c d").find("stdin:7: 4 path(s)"), std::string::npos);
  EXPECT_NE(error_of(R"({"left": "l.png", "right": )").find("stdin:7: not valid JSON"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"left": "l", "rigth": "r"})").find("unknown key \"rigth\""),
            std::string::npos);
  EXPECT_NE(error_of(R"({"left": "l", "right": 3})").find("\"right\" must be a non-empty string"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"left": "l"})").find("needs \"left\" and \"right\""), std::string::npos);
  for (const char* id : {"..", ".", "a/b"}) {
    const std::string line = std::string(R"({"left": "l", "right": "r", "id": ")") + id + "\"}";
    EXPECT_NE(error_of(line).find("is not one folder name"), std::string::npos) << id;
  }
  EXPECT_EQ(error_of(R"({"left": "l", "right": "r", "id": "ok"})"), "");
  EXPECT_NE(error_of(R"({"left": "l", "right": "r", "left": "m"})")
                .find("stdin:7: the key \"left\" is given twice"),
            std::string::npos);
}

TEST(FrameRequests, ALineIsUtf8TextWithoutNul) {
  EXPECT_EQ(error_of("caf\xC3\xA9/l.png caf\xC3\xA9/r.png"), "");  // é, two bytes
  EXPECT_EQ(error_of("\xF0\x9F\x93\xB7/l.png r.png"), "");         // a four-byte character
  EXPECT_NE(error_of("caf\xE9/l.png r.png").find("stdin:7: byte 0xE9 at column 4 is not UTF-8"),
            std::string::npos);
  EXPECT_NE(error_of("\xC0\xAF/l.png r.png").find("byte 0xC0 at column 1"), std::string::npos)
      << "an overlong form";
  EXPECT_NE(error_of("l.png r.png\xE2\x82").find("column 12"), std::string::npos) << "cut short";
  EXPECT_NE(error_of("\xED\xA0\x80 r.png").find("column 1"), std::string::npos) << "a surrogate";
  EXPECT_NE(error_of(std::string("l.png\0.png r.png", 17)).find("stdin:7: a NUL byte at column 6"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"left": "l.png\u0000.png", "right": "r.png"})")
                .find("stdin:7: \"left\" holds a NUL"),
            std::string::npos);
}

TEST(FrameRequests, ALongLineIsCutAndSaidToBe) {
  std::istringstream in(std::string(10, 'a') + "\nshort\nlast");
  bool too_long = false;
  EXPECT_EQ(read_request_line(in, 4, &too_long), "aaaa");
  EXPECT_TRUE(too_long);
  EXPECT_EQ(read_request_line(in, 4, &too_long), "shor");
  EXPECT_TRUE(too_long);
  EXPECT_EQ(read_request_line(in, 8, &too_long), "last");
  EXPECT_FALSE(too_long);
  EXPECT_FALSE(read_request_line(in, 8, &too_long));
}

TEST(FrameRequests, AnIdServedTwiceIsRefusedNamingTheFirstLine) {
  RequestIds ids;
  ids.claim("cam_a", "stdin:1", 1);
  ids.claim("000001", "stdin:2", 2);
  try {
    ids.claim("cam_a", "stdin:9", 9);
    FAIL() << "expected the second cam_a to be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stdin:9: id \"cam_a\" was served already (line 1)"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tristereo
