#include "core/pipeline.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <vector>

namespace tristereo {
namespace {

// A counting source of `n` items.
std::function<std::optional<int>()> count_to(int n, std::atomic<int>* read = nullptr) {
  auto next = std::make_shared<int>(0);
  return [next, n, read]() -> std::optional<int> {
    if (*next >= n) return std::nullopt;
    if (read) ++*read;
    return (*next)++;
  };
}

TEST(Pipeline, ItemsAreWrittenInTheOrderTheyWereReadWhateverTheStagesSpeeds) {
  std::vector<int> written;
  PipelineStages<int, int> stages;
  stages.read = count_to(50);
  stages.compute = [](int i) {  // uneven compute times
    if (i % 7 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    return i * i;
  };
  stages.write = [&](int v) { written.push_back(v); };
  run_pipeline(stages);
  ASSERT_EQ(written.size(), 50u);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(written[i], i * i);
}

TEST(Pipeline, ASlowWriterHoldsTheReaderAFewItemsAhead) {
  std::atomic<int> read{0}, written{0}, most_ahead{0};
  PipelineStages<int, int> stages;
  stages.read = count_to(30, &read);
  stages.compute = [](int i) { return i; };
  stages.write = [&](int) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    most_ahead = std::max(most_ahead.load(), read.load() - written.load());
    ++written;
  };
  run_pipeline(stages, 2);
  EXPECT_EQ(written, 30);
  // two waiting in each queue, one in compute, one in write, one being read
  EXPECT_LE(most_ahead, 7);
}

TEST(Pipeline, TheFirstErrorStopsEveryStageAndIsRethrown) {
  for (int failing = 0; failing < 3; ++failing) {
    int written = 0;
    PipelineStages<int, int> stages;
    auto source = count_to(1000);
    stages.read = [&, source]() -> std::optional<int> {
      std::optional<int> i = source();
      if (failing == 0 && i == 5) throw std::runtime_error("read 5");
      return i;
    };
    stages.compute = [&](int i) {
      if (failing == 1 && i == 5) throw std::runtime_error("compute 5");
      return i;
    };
    stages.write = [&](int i) {
      if (failing == 2 && i == 5) throw std::runtime_error("write 5");
      ++written;
    };
    try {
      run_pipeline(stages);
      ADD_FAILURE() << "no error from stage " << failing;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(" 5"), std::string::npos) << e.what();
    }
    EXPECT_EQ(written, 5) << "stage " << failing;  // items 0..4 only
  }
}

}  // namespace
}  // namespace tristereo
