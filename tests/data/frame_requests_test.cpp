#include "data/frame_requests.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"

namespace tristereo {
namespace {

// The message of the Error that parsing `line` throws ("" when it throws none).
std::string error_of(const std::string& line) {
  try {
    parse_frame_request(line, "stdin", 7, 0);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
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

TEST(FrameRequests, BlankAndCommentLinesAreSkipped) {
  EXPECT_FALSE(parse_frame_request("", "stdin", 1, 0));
  EXPECT_FALSE(parse_frame_request(" \t\r", "stdin", 1, 0));
  EXPECT_FALSE(parse_frame_request("  # l.png r.png", "stdin", 1, 0));
}

TEST(FrameRequests, BadLinesAreErrorsNamingTheLineAndWhatWasExpected) {
  EXPECT_NE(error_of("only_one.png").find("stdin:7: 1 path(s); expected LEFT [MIDDLE] RIGHT"),
            std::string::npos);
  EXPECT_NE(error_of("a b c d").find("stdin:7: 4 path(s)"), std::string::npos);
  EXPECT_NE(error_of(R"({"left": "l.png", "right": )").find("stdin:7: not a JSON object"),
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
}

}  // namespace
}  // namespace tristereo
