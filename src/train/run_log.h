#pragma once

#include <cstdint>
#include <string>

namespace tristereo {

// A resumed run continues from its checkpoint, which is older than the last lines its logs hold
// when it was killed: those steps are trained and logged again. Before appending, each log
// (log.jsonl, train.tsv, validation.tsv) drops its lines of steps after the checkpoint's `step`:
// JSON lines by their "step", TSV rows by their first column; lines without a step are kept.
// Rewritten atomically; a missing file is left missing.
void truncate_log_after(const std::string& path, int64_t step);

}  // namespace tristereo
