#include "train/run_log.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/file_util.h"
#include "test_util.h"

namespace tristereo {
namespace {

TEST(RunLog, AResumedRunDropsTheLinesOfStepsAfterItsCheckpoint) {
  testing::TempDir dir;
  const std::string jsonl = dir.file("log.jsonl"), tsv = dir.file("train.tsv");
  write_file_atomically(jsonl,
                        "{\"type\":\"train\",\"step\":10,\"loss\":1.5}\n"
                        "{\"type\":\"validation\",\"step\":20,\"epe\":2.0}\n"
                        "{\"type\":\"note\"}\n"
                        "{\"type\":\"train\",\"step\":30,\"loss\":1.2}\n");
  write_file_atomically(tsv, "10\t1.5\t0.001\n20\t1.3\t0.001\n30\t1.2\t0.001\n");
  truncate_log_after(jsonl, 20);
  truncate_log_after(tsv, 20);
  EXPECT_EQ(testing::read_text(jsonl),
            "{\"type\":\"train\",\"step\":10,\"loss\":1.5}\n"
            "{\"type\":\"validation\",\"step\":20,\"epe\":2.0}\n"
            "{\"type\":\"note\"}\n");
  EXPECT_EQ(testing::read_text(tsv), "10\t1.5\t0.001\n20\t1.3\t0.001\n");
  // Nothing after the step: the file as it was; a missing log stays missing.
  truncate_log_after(tsv, 100);
  EXPECT_EQ(testing::read_text(tsv), "10\t1.5\t0.001\n20\t1.3\t0.001\n");
  truncate_log_after(dir.file("validation.tsv"), 5);
  EXPECT_FALSE(std::filesystem::exists(dir.file("validation.tsv")));
}

}  // namespace
}  // namespace tristereo
