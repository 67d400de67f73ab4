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
MergeOutcome mergeRun(const RunPlan& run, std::ostream* log, std::vector<MissingPart>* missing = nullptr);

}  // namespace advpr
