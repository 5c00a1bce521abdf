#include "eval/score_file.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"

namespace tristereo {
namespace {

// A method's scores on `n` samples whose sums are known, with a pool.
MethodScore scored(int n, int first) {
  MethodScore m;
  m.name = "tri_sgm";
  m.has_confidence = true;
  m.pool = std::make_shared<PooledSparsification>();
  for (int i = 0; i < n; ++i) {
    MetricBreakdown b;
    b.all = {100 + first + i, 0.1 * (first + i) + 1.0 / 3, 2.5, 3, 4, 1, 2, 0};
    b.ranges[1] = b.all;
    m.ids.push_back("s" + std::to_string(first + i));
    m.sample_sums.push_back(b);
    m.total.add(b);
    m.per_sample.push_back(finalize(b.all));
    m.curves.push_back(sparsification_curve({0.5f, 1.5f}, {0.9f, 0.1f}));
    m.pool->add({0.5f, 1.5f + static_cast<float>(first + i)}, {0.9f, 0.1f});
  }
  m.seconds = 1.25;
  return m;
}

ScoredRun run_of(int shard, int shards, int n, int first) {
  return {"carla", shard, shards, 32, 1, false, false, {scored(n, first)}};
}

TEST(ScoreFile, ScoresRoundTripExactly) {
  const ScoredRun run = run_of(2, 3, 3, 10);
  const ScoredRun back = parse_scores(scores_json(run), "scores.json");
  const MethodScore &a = run.methods[0], &b = back.methods[0];
  EXPECT_EQ(back.shard, 2);
  EXPECT_EQ(b.ids, a.ids);
  EXPECT_EQ(b.total.all.abs_error, a.total.all.abs_error);  // exact: doubles round-trip
  EXPECT_EQ(b.total.ranges[1].pixels, a.total.ranges[1].pixels);
  EXPECT_EQ(b.per_sample[2].epe, a.per_sample[2].epe);
  EXPECT_EQ(b.curves[1].epe, a.curves[1].epe);
  EXPECT_EQ(b.pool->curve().epe, a.pool->curve().epe);
}

TEST(ScoreFile, ShardsMergeInOrderAsOneRun) {
  const ScoredRun whole = run_of(1, 1, 5, 0);
  const ScoredRun merged =
      merge_scored_runs({{"b", run_of(2, 2, 3, 2)}, {"a", run_of(1, 2, 2, 0)}});  // any order
  const MethodScore &w = whole.methods[0], &m = merged.methods[0];
  EXPECT_EQ(m.ids, w.ids);
  EXPECT_EQ(m.total.all.abs_error, w.total.all.abs_error);  // added sample by sample, in order
  EXPECT_EQ(m.mean_over_samples().epe, w.mean_over_samples().epe);
  EXPECT_EQ(m.pool->pixels(), w.pool->pixels());
  EXPECT_EQ(m.seconds, 2.5);
  auto error_of = [](const std::vector<std::pair<std::string, ScoredRun>>& shards) {
    try {
      merge_scored_runs(shards);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of({{"a", run_of(1, 2, 2, 0)}}).find("shard 2/2 is missing"), std::string::npos);
  EXPECT_NE(
      error_of({{"a", run_of(1, 2, 2, 0)}, {"c", run_of(1, 2, 2, 0)}}).find("c: shard 1 again"),
      std::string::npos);
  ScoredRun other = run_of(2, 2, 3, 2);
  other.maxdisp = 64;
  EXPECT_NE(error_of({{"a", run_of(1, 2, 2, 0)}, {"d", other}}).find("d: evaluated otherwise"),
            std::string::npos);
  ScoredRun sequence = run_of(1, 2, 2, 0), next = run_of(2, 2, 3, 2);
  sequence.sequence = next.sequence = true;
  EXPECT_NE(error_of({{"a", sequence}, {"b", next}}).find("sequence's flicker"), std::string::npos);
}

TEST(ScoreFile, AFileThatIsNotScoresNamesWhatIsWrong) {
  auto error_of = [](const std::string& text) {
    try {
      parse_scores(text, "x/scores.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("{}").find("x/scores.json: no \"scores_of\""), std::string::npos);
  std::string text = scores_json(run_of(1, 1, 1, 0));
  text.replace(text.find("\"shards\":1"), 10, "\"shards\":0");
  EXPECT_NE(error_of(text).find("shard 1 of 0"), std::string::npos) << error_of(text);
}

}  // namespace
}  // namespace tristereo
