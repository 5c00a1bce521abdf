#include "run/request_server.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "data/image_io.h"
#include "fake_method.h"
#include "test_util.h"

namespace tristereo {
namespace {

std::vector<nlohmann::json> replies_of(const std::string& text) {
  std::vector<nlohmann::json> replies;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) replies.push_back(nlohmann::json::parse(line));
  return replies;
}

TEST(RequestServer, EachRequestIsAnsweredInItsOrderAndTheFailuresAreCounted) {
  const testing::TempDir dir;
  const cv::Mat grey(8, 40, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5));
  for (const std::string v : {"l.png", "m.png", "r.png"}) write_png(dir.file(v), grey);
  std::istringstream in(dir.file("l.png") + " " + dir.file("m.png") + " " + dir.file("r.png") +
                        "\n" + dir.file("l.png") + " " + dir.file("missing.png") + "\n" +
                        "{\"left\": \"" + dir.file("l.png") + "\", \"right\": \"" +
                        dir.file("r.png") + "\", \"id\": \"pair\"}\n");
  std::ostringstream out;
  testing::FakeMethod method;
  RunOptions run;
  run.out = dir.file("out");
  const std::string m =
      testing::thrown_message([&] { serve_requests(method, in, out, nullptr, nullptr, run); });
  EXPECT_NE(m.find("1 of 3 requests failed"), std::string::npos) << m;
  const std::vector<nlohmann::json> r = replies_of(out.str());
  ASSERT_EQ(r.size(), 3u) << out.str();
  EXPECT_EQ(r[0]["line"], 1);
  EXPECT_EQ(r[0]["id"], "000000");
  EXPECT_EQ(r[0]["out"], dir.file("out/000000"));
  EXPECT_FALSE(r[0]["files"].empty());
  EXPECT_EQ(r[1]["line"], 2);
  EXPECT_NE(r[1]["error"].get<std::string>().find("missing.png"), std::string::npos);
  EXPECT_EQ(r[2]["id"], "pair");
  EXPECT_TRUE(r[2].contains("files"));
  EXPECT_EQ(method.l_shaped, 0);
}

// A request naming "top" is an L-shaped rig's frame: the method sees its Top view.
TEST(RequestServer, ARequestWithATopViewRunsAsAnLShapedRig) {
  const testing::TempDir dir;
  const cv::Mat grey(8, 40, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5));
  for (const std::string v : {"l.png", "t.png", "r.png"}) write_png(dir.file(v), grey);
  std::istringstream in("{\"left\": \"" + dir.file("l.png") + "\", \"top\": \"" +
                        dir.file("t.png") + "\", \"right\": \"" + dir.file("r.png") + "\"}\n");
  std::ostringstream out;
  testing::FakeMethod method;
  RunOptions run;
  run.out = dir.file("out");
  serve_requests(method, in, out, nullptr, nullptr, run);
  EXPECT_EQ(method.l_shaped, 1);
  const std::vector<nlohmann::json> r = replies_of(out.str());
  ASSERT_EQ(r.size(), 1u) << out.str();
  EXPECT_TRUE(r[0].contains("files")) << out.str();
}

}  // namespace
}  // namespace tristereo
