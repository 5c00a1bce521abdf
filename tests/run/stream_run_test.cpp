#include "run/stream_run.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "data/pfm.h"
#include "fake_method.h"
#include "test_util.h"

namespace tristereo {
namespace {

using testing::FakeMethod;
using testing::grey_sample;

// The frames `ids` in order; an id starting with '!' comes with a reading error.
FrameSource frames_of(std::vector<std::string> ids) {
  auto next = std::make_shared<size_t>(0);
  return [ids, next]() -> std::optional<StreamFrame> {
    if (*next >= ids.size()) return std::nullopt;
    const std::string id = ids[(*next)++];
    StreamFrame f;
    f.sample = grey_sample(id);
    if (id[0] == '!') f.error = id + ": unreadable";
    return f;
  };
}

RunOptions run_into(const std::string& out) {
  RunOptions run;
  run.out = out;
  run.outputs.png = run.outputs.color = false;  // disparity.pfm alone: quick
  return run;
}

TEST(StreamRun, AStreamsOutputsAreThoseOfItsFramesRunOneByOne) {
  const testing::TempDir dir;
  FakeMethod method;
  const RunOptions stream = run_into(dir.file("stream"));
  const StreamStats stats =
      run_stream(method, frames_of({"f0", "f1", "f2", "f3"}), 4, nullptr, nullptr, stream);
  EXPECT_EQ(stats.frames, 4);
  EXPECT_EQ(stats.failed, 0);
  const RunOptions alone = run_into(dir.file("alone"));
  for (const std::string id : {"f0", "f1", "f2", "f3"}) {
    const std::string one = dir.file("alone/" + id);
    write_outputs(predict_sample(method, grey_sample(id), one, nullptr, alone), method, nullptr,
                  alone);
    const std::string a = testing::read_text(one + "/disparity.pfm");
    EXPECT_FALSE(a.empty());
    EXPECT_EQ(testing::read_text(dir.file("stream/" + id + "/disparity.pfm")), a) << id;
    EXPECT_TRUE(std::filesystem::exists(one + "/confidence.pfm"));
  }
}

TEST(StreamRun, AFrameThatFailsEndsTheStreamUnlessItsErrorStaysWithIt) {
  const testing::TempDir dir;
  FakeMethod method;
  const RunOptions run = run_into(dir.path().string());
  EXPECT_NE(testing::thrown_message([&] {
              run_stream(method, frames_of({"f0", "bad", "f2"}), -1, nullptr, nullptr, run);
            }).find("bad: this sample fails"),
            std::string::npos);
  std::vector<std::string> seen;
  const StreamStats stats = run_stream(
      method, frames_of({"f0", "bad", "!f2", "f3"}), -1, nullptr, nullptr, run,
      [&](const Prediction& p) { seen.push_back(p.sample.id + "|" + p.error); }, true);
  EXPECT_EQ(stats.frames, 2);
  EXPECT_EQ(stats.failed, 2);
  EXPECT_EQ(seen, (std::vector<std::string>{"f0|", "bad|bad: this sample fails",
                                            "!f2|!f2: unreadable", "f3|"}));
}

TEST(StreamRun, SeedRangeSeedsEachFrameByTheOneBefore) {
  const testing::TempDir dir;
  FakeMethod method;
  RunOptions run = run_into(dir.path().string());
  run_stream(method, frames_of({"f0", "f1"}), -1, nullptr, nullptr, run);
  EXPECT_EQ(method.limits, (std::vector<int>{0, 0}));
  run.seed_range = true;
  run_stream(method, frames_of({"f0", "f1", "f2"}), -1, nullptr, nullptr, run);
  ASSERT_EQ(method.limits.size(), 5u);
  EXPECT_EQ(method.limits[2], 0);  // a new stream starts unseeded
  EXPECT_GT(method.limits[3], 0);
  EXPECT_EQ(method.limits[4], method.limits[3]);
}

TEST(StreamRun, TheReportIsWrittenAsJson) {
  const testing::TempDir dir;
  FakeMethod method;
  RunOptions run = run_into(dir.path().string());
  run.json = dir.file("stream.json");
  StreamStats stats;
  stats.frames = 4;
  stats.failed = 1;
  stats.seconds = 2;
  stats.compute_seconds = 1;
  report_stream(stats, method, run);
  const nlohmann::json j = nlohmann::json::parse(testing::read_text(run.json));
  EXPECT_EQ(j["method"], "fake method");
  EXPECT_EQ(j["frames"], 4);
  EXPECT_EQ(j["failed"], 1);
  EXPECT_DOUBLE_EQ(j["frames_per_second"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["compute_seconds_per_frame"].get<double>(), 0.25);
}

}  // namespace
}  // namespace tristereo
