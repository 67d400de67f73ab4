// Internal to libadvpr_core: is a part file usable for a unit of a run? Every
// part is checked before it is resumed from or merged: intact (its checksum),
// labelled for the unit, of the run's configuration and inputs, and fitting
// the plan's indices and lengths (Study::problemIn). One that is not is set
// aside, so it never reaches a writer and never blocks a good copy.
#pragma once
#include "run/part.hpp"
#include "run/plan.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace advpr {

struct PartCheck {
  std::optional<Part> part;  // usable
  std::string problem;       // why not, naming the file; both empty: there is no file
};
PartCheck checkPart(const RunPlan& run, const WorkUnit& unit, const std::filesystem::path& file);

// Moves an unusable part (and its files) to <run>/parts/rejected/; returns where it went.
std::filesystem::path setAside(const RunPlan& run, const std::filesystem::path& file);

// The unit's own part (in run's parts folder) checked; an unusable one is set
// aside, and the problem says where it went.
PartCheck checkOwnPart(const RunPlan& run, const WorkUnit& unit);

// A unit without a usable part, and why ("" when no file was there).
struct MissingPart {
  std::string unit, problem;
};

}  // namespace advpr
