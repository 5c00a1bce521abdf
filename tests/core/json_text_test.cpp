#include "core/json_text.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "test_util.h"

namespace tristereo {
namespace {

std::string error_of(const std::string& text) {
  return testing::thrown_message([&] { parse_json_text(text, "file.json"); });
}

TEST(JsonText, AKeyGivenTwiceInOneObjectIsAnErrorNamingIt) {
  EXPECT_EQ(parse_json_text(R"({"a": 1, "b": {"a": 2}, "c": [{"a": 3}, {"a": 4}]})", "f")["b"]["a"],
            2);
  EXPECT_NE(error_of(R"({"a": 1, "a": 2})").find("file.json: the key \"a\" is given twice"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"x": {"k": 1, "j": 2, "k": 3}})").find("the key \"k\" is given twice"),
            std::string::npos);
  EXPECT_NE(error_of(R"([{"k": 1}, {"k": 2, "k": 2}])").find("the key \"k\""), std::string::npos);
}

TEST(JsonText, TextThatIsNotJsonNamesTheFile) {
  EXPECT_NE(error_of("{").find("file.json: not valid JSON"), std::string::npos);
  EXPECT_NE(error_of("1e999").find("file.json: not valid JSON"), std::string::npos);
  EXPECT_NE(error_of("").find("file.json: not valid JSON"), std::string::npos);
  EXPECT_NE(error_of(std::string(100000, '[') + std::string(100000, ']'))
                .find("file.json: nested more than 64 levels deep"),
            std::string::npos);
  EXPECT_EQ(error_of(std::string(60, '[') + std::string(60, ']')), "");
}

}  // namespace
}  // namespace tristereo
