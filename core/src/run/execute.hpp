// Internal to libadvpr_core: computes work units of a plan and writes each
// one's part. Units of one descriptor share its loaded features and fitted
// detectors; contiguous trial blocks run as one paradigm call (so a process
// keeps all its cores busy) and are split into their parts afterwards.
#pragma once
#include "run/part.hpp"
#include "run/plan.hpp"

#include <optional>

#include <ostream>
#include <vector>

namespace advpr {

// The unit's part if it is present, readable and of this configuration and
// inputs (anything else is computed again).
std::optional<Part> validPart(const RunPlan& run, const WorkUnit& unit);
bool partDone(const RunPlan& run, const WorkUnit& unit);

// Computes `units` (indices into run.units) that have no valid part yet.
// Returns how many it computed.
std::size_t executeUnits(const RunPlan& run, const PreparedRun& prepared, const std::vector<std::size_t>& units,
                         Registry& registry, std::ostream* log);

}  // namespace advpr
