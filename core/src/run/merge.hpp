// Internal to libadvpr_core: the one writer of a run's results. Reads every
// unit's part, assembles them in plan order (trials ascending, descriptors in
// manifest order) and writes the result files, manifest.resolved.yaml and,
// last, record.json -- the same bytes whichever processes computed the parts.
#pragma once
#include "run/part_check.hpp"
#include "run/plan.hpp"

#include <ostream>
#include <string>
#include <vector>

namespace advpr {

enum class MergeOutcome { Merged, AlreadyFinished, MissingParts };

// Under a lock on the run folder, so shards finishing together merge once.
// Unusable parts are set aside (run/part_check.hpp); `missing` (if set)
// receives every unit without a usable part and why.
// Its tables are printed to `tables` (null: `log`), progress and notes to `log`.
MergeOutcome mergeRun(const RunPlan& run, std::ostream* log, std::vector<MissingPart>* missing = nullptr,
                      std::ostream* tables = nullptr);

// After a merge: the run's report (when it asks for one); a signal that came
// meanwhile stops here, the run's results being complete (run/merge_shards.cpp).
void reportMerged(const RunPlan& run, std::ostream* log);
// Fails naming every unit without a usable part ((run, part) pairs), why, the
// shard that owns it, and the commands that compute those shards again.
[[noreturn]] void failMissing(const Plan& plan, const std::filesystem::path& output,
                              const std::vector<std::pair<std::size_t, MissingPart>>& missing, bool merge_hint);

}  // namespace advpr
