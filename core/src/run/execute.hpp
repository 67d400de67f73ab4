// Internal to libadvpr_core: computes work units of a plan and writes each
// one's part. Units of one descriptor share its loaded features and fitted
// detectors; contiguous trial blocks run as one paradigm call (so a process
// keeps all its cores busy) and are split into their parts afterwards.
#pragma once
#include "run/plan.hpp"

#include <ostream>
#include <vector>

namespace advpr {

// Is the unit's part present, readable and of this configuration and inputs?
bool partDone(const RunPlan& run, const WorkUnit& unit);

// Computes `units` (indices into run.units) that have no valid part yet.
// Returns how many it computed.
std::size_t executeUnits(const RunPlan& run, const PreparedRun& prepared, const std::vector<std::size_t>& units,
                         Registry& registry, std::ostream* log);

}  // namespace advpr
