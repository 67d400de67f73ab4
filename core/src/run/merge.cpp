#include "run/merge.hpp"

#include <advpr/atomic_file.hpp>

#include "base/file_lock.hpp"
#include "results/results.hpp"
#include "run/part.hpp"
#include "run/part_check.hpp"
#include "run/study.hpp"

#include <algorithm>
#include <set>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// The run's record: its plan's identity, and the parts' hosts, times and descriptors.
RunRecord recordOf(const RunPlan& run, const std::vector<Part>& parts) {
  RunRecord record;
  record.run = run.id;
  record.host = hostName();
  record.work_units = run.units.size();
  std::set<std::string> hosts;
  record.started = parts.front().started;
  // Each descriptor's record from the first part that describes it.
  std::vector<std::optional<DescriptorRecord>> descriptors(run.descriptors.size());
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const Part& p = parts[i];
    hosts.insert(p.host);
    record.seconds += p.seconds;
    record.simulation_seconds += p.simulation_seconds;
    record.started = std::min(record.started, p.started);
    record.finished = std::max(record.finished, p.finished);
    const int d = run.units[i].descriptor;
    for (std::size_t k = 0; k < p.descriptors.size(); ++k) {
      const std::size_t at = d >= 0 ? static_cast<std::size_t>(d) : k;
      if (at < descriptors.size() && !descriptors[at]) descriptors[at] = p.descriptors[k];
    }
  }
  record.hosts.assign(hosts.begin(), hosts.end());
  for (const auto& d : descriptors)
    if (d) record.descriptors.push_back(*d);
  return record;
}

// Each study's parts in plan order, then each study's results written in the
// registered order; returns the printed summary and sets the record's steps.
std::string writeStudies(const RunPlan& run, const std::vector<Part>& parts, RunRecord& record) {
  std::vector<std::pair<const Study*, std::unique_ptr<StudyMerge>>> merges;
  for (const Study* study : studies()) merges.emplace_back(study, nullptr);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const WorkUnit& unit = run.units[i];
    auto it = std::find_if(merges.begin(), merges.end(), [&](const auto& sm) { return unit.study == sm.first->name(); });
    if (it == merges.end()) studyNamed(unit.study, planFile(run.output).string());  // fails naming the study
    if (!it->second) it->second = it->first->merger(run);
    it->second->add(unit, parts[i]);
  }
  std::string table;
  for (auto& [study, merge] : merges) {
    if (!merge) continue;
    const StudyOutput out = merge->write();
    table += out.table;
    if (run.id.kind == study->name()) record.steps = out.steps;  // the experiment kind's own study counts the steps
  }
  return table;
}

// Everything in the parts is in the results now: the run's own part files go,
// and the folder if nothing else is in it (never a file advpr did not write).
// Shared parts stay until the sweep's last run is merged (removeSharedParts).
void removeParts(const RunPlan& run) {
  std::error_code ec;
  for (const auto& unit : run.units)
    if (unit.shared.empty()) fs::remove(partFile(run, unit), ec);
  fs::remove(partsDir(run), ec);  // only when empty
}

}  // namespace

MergeOutcome mergeRun(const RunPlan& run, std::ostream* log, std::vector<MissingPart>* missing, std::ostream* tables) {
  ensureDirectory(run.output, "output folder");
  const FileLock lock(run.output / ".merge.lock", "merging " + run.output.string(), log);
  if (finishedRun(run) == Finished::Same) return MergeOutcome::AlreadyFinished;
  // Each part decoded and checked once; an unusable one is set aside and counts as missing.
  std::vector<MissingPart> absent;
  std::vector<Part> parts;
  for (const auto& unit : run.units) {
    PartCheck check = checkOwnPart(run, unit);
    if (check.part) parts.push_back(std::move(*check.part));
    else absent.push_back({unit.id, check.problem});
  }
  if (!absent.empty()) {
    if (missing) missing->insert(missing->end(), absent.begin(), absent.end());
    return MergeOutcome::MissingParts;
  }
  RunRecord record = recordOf(run, parts);
  const std::string table = writeStudies(run, parts, record);
  writeFileAtomic(run.output / "manifest.resolved.yaml", run.id.resolved_manifest);
  // Written last: its presence marks the run as finished.
  writeFileAtomic(run.output / "record.json", recordJson(record));
  removeParts(run);
  if (std::ostream* out = tables ? tables : log) *out << "\n" << table << "\n" << std::flush;
  if (log) *log << fmt::format("  results in {} ({:.1f} s of work)\n", run.output.string(), record.seconds);
  return MergeOutcome::Merged;
}

}  // namespace advpr
