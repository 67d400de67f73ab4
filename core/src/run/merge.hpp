// Internal to libadvpr_core: the one writer of a run's results. Reads every
// unit's part, assembles them in plan order (trials ascending, descriptors in
// manifest order) and writes the result files, manifest.resolved.yaml and,
// last, record.json -- the same bytes whichever processes computed the parts.
#pragma once
#include "run/plan.hpp"

#include <ostream>
#include <string>
#include <vector>

namespace advpr {

enum class MergeOutcome { Merged, AlreadyFinished, MissingParts };

// Under a lock on the run folder, so shards finishing together merge once.
// `missing` (if set) receives the ids of absent parts.
MergeOutcome mergeRun(const RunPlan& run, std::ostream* log, std::vector<std::string>* missing = nullptr);

}  // namespace advpr
