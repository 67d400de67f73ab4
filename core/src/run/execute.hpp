// Internal to libadvpr_core: computes work units of a plan and writes each
// one's part as soon as it finishes. Units of one descriptor share its loaded
// features and fitted detectors; each unit is one study call (its trials or
// jobs over all the process's threads).
#pragma once
#include "base/progress.hpp"
#include "run/part.hpp"
#include "run/plan.hpp"
#include "run/study.hpp"

#include <memory>
#include <optional>

#include <ostream>
#include <vector>

namespace advpr {

// The unit's part if it is present and usable (run/part_check.hpp); an
// unusable one is set aside, said on `log`, and the unit computed again.
std::optional<Part> validPart(const RunPlan& run, const WorkUnit& unit, std::ostream* log);

// Computes units one at a time and writes each one's part when it finishes,
// keeping the last descriptor group's inputs (features, fitted detectors)
// loaded for the next unit of the same group.
class UnitExecutor {
 public:
  UnitExecutor(Registry& registry, std::ostream* log);
  ~UnitExecutor();
  void compute(const RunPlan& run, const PreparedRun& prepared, const WorkUnit& unit, const UnitProgress& progress);
  std::size_t computed() const { return computed_; }

 private:
  struct Group;
  Group& groupFor(const RunPlan& run, const PreparedRun& prepared, const WorkUnit& unit);
  Registry& registry_;
  std::ostream* log_;
  std::unique_ptr<Group> group_;
  const RunPlan* shared_run_ = nullptr;  // the run shared_images_ holds images of
  std::unique_ptr<SharedAttackedImages> shared_images_;
  std::size_t computed_ = 0;
};

// Computes `units` (indices into run.units) that have no valid part yet.
// Returns how many it computed. `work`, when set, counts them (and the
// skipped ones) for the progress lines' overall share and ETA.
std::size_t executeUnits(const RunPlan& run, const PreparedRun& prepared, const std::vector<std::size_t>& units,
                         Registry& registry, std::ostream* log, WorkProgress* work = nullptr);

}  // namespace advpr
