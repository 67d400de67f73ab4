#include "run/execute.hpp"

#include "loop/detector_stage.hpp"
#include "base/progress.hpp"
#include "run/study.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/interrupt.hpp>

#include <algorithm>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// The run's manifest cut to descriptor d (every descriptor for d < 0); a
// detector's model file becomes the descriptor's own (modelPerDescriptor).
Manifest manifestOfDescriptor(const Manifest& m, int d) {
  Manifest sub = m;
  if (d < 0) return sub;
  sub.descriptors = {m.descriptors[static_cast<std::size_t>(d)]};
  if (m.descriptors.size() > 1)
    for (auto& method : sub.methods)
      if (method.detector) *method.detector = modelPerDescriptor(*method.detector, sub.descriptors[0].label);
  return sub;
}

// The last of the pending units from k on that continue k's block range
// (same study, each beginning where the previous ends): they run as one call.
std::size_t lastContiguous(const RunPlan& run, const std::vector<std::size_t>& pending, std::size_t k,
                           std::size_t end) {
  std::size_t last = k;
  while (last + 1 < end && run.units[pending[last + 1]].study == run.units[pending[k]].study &&
         run.units[pending[last + 1]].begin == run.units[pending[last]].end)
    ++last;
  return last;
}

// One call's units written as parts, each with its share of the call's time
// (by its trials or jobs; the group's set-up goes to the group's first call).
void writeParts(const RunPlan& run, const std::vector<const WorkUnit*>& units, std::vector<UnitOutcome>& outcomes,
                const RunInputs& inputs, const std::string& started, double seconds, double setup_seconds) {
  if (outcomes.size() != units.size())
    fail("internal: study '{}' returned {} outcomes for {} units", units.front()->study, outcomes.size(), units.size());
  const double span = units.back()->end - units.front()->begin;
  for (std::size_t i = 0; i < units.size(); ++i) {
    const WorkUnit& unit = *units[i];
    const double share = span > 0 ? (unit.end - unit.begin) / span : 1.0 / static_cast<double>(units.size());
    Part part;
    part.unit = unit.id;
    part.study = unit.study;
    part.manifest_hash = run.id.manifest_hash;
    part.inputs_hash = run.id.inputs_hash;
    part.host = hostName();
    part.started = started;
    part.descriptors = inputs.records;
    part.steps = outcomes[i].steps;
    part.payload = std::move(outcomes[i].payload);
    part.simulation_seconds = seconds * share;
    part.seconds = (seconds + setup_seconds) * share;
    part.finished = utcTimestamp();
    writePart(partFile(run, unit), part);
  }
}

// The pending units [g, end) of one descriptor: its inputs loaded (and its
// detectors fitted) once, then each contiguous stretch of a study as one call.
void executeGroup(const RunPlan& run, const PreparedRun& prepared, const std::vector<std::size_t>& pending,
                  std::size_t g, std::size_t end, Registry& registry, std::ostream* log) {
  const std::string started = utcTimestamp();
  const auto t0 = Clock::now();
  const Manifest sub = manifestOfDescriptor(prepared.manifest, run.units[pending[g]].descriptor);
  const RunInputs inputs = loadRunInputs(registry, sub, log, &prepared.listed);
  bool needs_methods = false;
  for (std::size_t k = g; k < end; ++k) needs_methods |= studyNamed(run.units[pending[k]].study).needsMethods();
  const auto methods = needs_methods ? buildMethods(registry, sub, inputs, log) : std::vector<MethodFactory>{};
  double setup_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  const StudyInputs in{run, sub, inputs, methods, registry, log};
  for (std::size_t k = g; k < end;) {
    const std::size_t last = lastContiguous(run, pending, k, end);
    std::vector<const WorkUnit*> units;
    for (std::size_t b = k; b <= last; ++b) units.push_back(&run.units[pending[b]]);
    const auto u0 = Clock::now();
    auto outcomes = studyNamed(units.front()->study).execute(in, units);
    writeParts(run, units, outcomes, inputs, started, std::chrono::duration<double>(Clock::now() - u0).count(),
               setup_seconds);
    setup_seconds = 0;  // charged to the group's first call
    checkInterrupt();
    k = last + 1;
  }
}

}  // namespace

std::optional<Part> validPart(const RunPlan& run, const WorkUnit& unit) {
  const fs::path file = partFile(run, unit);
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  try {
    Part p = readPart(file);
    if (p.unit == unit.id && p.study == unit.study && p.manifest_hash == run.id.manifest_hash &&
        p.inputs_hash == run.id.inputs_hash)
      return p;
  } catch (const Error&) {
    // unreadable (another advpr, a damaged disk): computed again
  }
  return std::nullopt;
}

bool partDone(const RunPlan& run, const WorkUnit& unit) { return validPart(run, unit).has_value(); }

std::size_t executeUnits(const RunPlan& run, const PreparedRun& prepared, const std::vector<std::size_t>& units,
                         Registry& registry, std::ostream* log) {
  std::vector<std::size_t> pending;
  for (std::size_t u : units)
    if (!partDone(run, run.units[u])) pending.push_back(u);
  if (pending.empty()) return 0;
  const Manifest& m = prepared.manifest;
  registry.loadDefault(m.plugin_path);
  ensureDirectory(m.output, "output folder");
  if (log)
    *log << fmt::format("advpr run {}{}{}\n", m.name, run.id.sweep_point.empty() ? "" : " [" + run.id.sweep_point + "]",
                        pending.size() == run.units.size() ? ""
                                                           : fmt::format(" ({} of its {} work units)", pending.size(),
                                                                         run.units.size()));
  // Consecutive units of one descriptor form a group that loads its inputs once.
  for (std::size_t g = 0; g < pending.size();) {
    const int d = run.units[pending[g]].descriptor;
    std::size_t end = g;
    while (end < pending.size() && run.units[pending[end]].descriptor == d) ++end;
    executeGroup(run, prepared, pending, g, end, registry, log);
    g = end;
  }
  return pending.size();
}

}  // namespace advpr
