#pragma once

// An evaluation's scores as a file (`eval --out DIR` writes DIR/scores.json): whole enough that
// the files of the N shards of one evaluation (`eval --shard K/N`) combine into the scores one
// process over all the samples gives (`eval --merge`): each sample's sums, ids and curves in
// order, the pooled sparsification's levels, the flicker's sums.

#include <string>
#include <vector>

#include "eval/evaluation.h"

namespace tristereo {

struct ScoredRun {
  std::string dataset;             // the dataset's kind
  int64_t shard = 1, shards = 1;   // the shard-th of `shards` parts
  double maxdisp = 0, resize = 1;  // pixels with 0 < d_gt < maxdisp; the views' resizing
  bool pair_mode = false, sequence = false;
  std::vector<MethodScore> methods;
};

std::string scores_json(const ScoredRun& run);
// Throws Error naming `origin` and the field where the text is not such a file.
ScoredRun parse_scores(const std::string& text, const std::string& origin);

// The shards 1..N of one evaluation (each with the file it came from, in any order) as one run:
// samples in the order of the shards, each method's sums added sample by sample as one process
// adds them. Throws Error naming the file where a shard is missing or given twice, or where its
// dataset, settings or methods differ from the first's; a sequence's flicker spans the shards'
// boundaries, so sequences are not merged.
ScoredRun merge_scored_runs(const std::vector<std::pair<std::string, ScoredRun>>& shards);

}  // namespace tristereo
