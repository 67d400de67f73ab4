#include "run/merge.hpp"

#include "data/file_lock.hpp"
#include "run/execute.hpp"
#include "run/part.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/results.hpp>

#include <algorithm>
#include <set>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// Copies the files a unit wrote (detector evaluation) into the run folder.
void moveFilesIntoRun(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  if (!fs::is_directory(from, ec)) return;
  for (const auto& entry : fs::recursive_directory_iterator(from)) {
    if (!entry.is_regular_file()) continue;
    if (entry.path().extension() == ".lock") continue;
    const fs::path target = to / fs::relative(entry.path(), from);
    ensureDirectory(target.parent_path(), "output folder");
    writeFileAtomic(target, readFile(entry.path()));
  }
}

}  // namespace

MergeOutcome mergeRun(const RunPlan& run, std::ostream* log, std::vector<std::string>* missing) {
  ensureDirectory(run.output, "output folder");
  const FileLock lock(run.output / ".merge.lock", "merging " + run.output.string(), log);
  if (finishedRun(run) == Finished::Same) return MergeOutcome::AlreadyFinished;
  // Each part decoded once: checked and kept.
  std::vector<std::string> absent;
  std::vector<Part> parts;
  for (const auto& unit : run.units) {
    auto part = validPart(run, unit);
    if (part) parts.push_back(std::move(*part));
    else absent.push_back(unit.id);
  }
  if (!absent.empty()) {
    if (missing) missing->insert(missing->end(), absent.begin(), absent.end());
    return MergeOutcome::MissingParts;
  }

  RunRecord record;
  record.host = hostName();
  record.seed = run.seed;
  record.trials = run.trials;
  record.threads = run.threads;
  record.manifest_file = run.manifest_file;
  record.overrides = run.overrides;
  record.sweep_point = run.sweep_point;
  record.kind = run.kind;
  record.dataset = run.dataset;
  record.manifest_hash = run.manifest_hash;
  record.inputs_hash = run.inputs_hash;
  record.resolved_manifest = run.resolved_manifest;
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

  const auto& ds = run.dataset;
  const std::size_t nd = run.descriptors.size();
  std::string table;
  // Paradigm: cells concatenated over trial blocks, in trial order.
  ParadigmResult paradigm;
  AblationResult ablation;
  bool has_paradigm = false, has_ablation = false;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const WorkUnit& unit = run.units[i];
    const Part& p = parts[i];
    if (unit.kind == UnitKind::Paradigm) {
      if (!has_paradigm) {
        has_paradigm = true;
        paradigm.descriptors = run.descriptors;
        paradigm.methods = p.methods;
        paradigm.cells.assign(nd, std::vector<CellResult>(p.methods.size()));
      }
      if (p.methods != paradigm.methods || p.cells.size() != p.methods.size())
        fail("{}: its methods differ from the run's other parts; delete the parts folder and re-run",
             partFile(run, unit).string());
      for (std::size_t k = 0; k < p.cells.size(); ++k) {
        auto& cell = paradigm.cells[static_cast<std::size_t>(unit.descriptor)][k];
        const auto& add = p.cells[k];
        cell.trials.insert(cell.trials.end(), add.trials.begin(), add.trials.end());
        cell.errors.insert(cell.errors.end(), add.errors.begin(), add.errors.end());
        cell.trial_steps.insert(cell.trial_steps.end(), add.trial_steps.begin(), add.trial_steps.end());
      }
      paradigm.steps += p.steps;
    } else if (unit.kind == UnitKind::Ablation) {
      if (!has_ablation) {
        has_ablation = true;
        ablation.descriptors = run.descriptors;
        ablation.groups = p.ablation.groups;
        ablation.fractions = p.ablation.fractions;
      }
      for (AblationSample s : p.ablation.samples) {
        if (unit.descriptor >= 0) s.descriptor = unit.descriptor;
        ablation.samples.push_back(s);
      }
    } else {
      moveFilesIntoRun(filesDir(partFile(run, unit)), run.output);
      table = p.table;
      record.steps = p.steps;
    }
  }
  if (has_paradigm) {
    table = writeParadigmResults(run.output, paradigm, ds.unit, ds.name, ds.unit_label, run.protocol);
    record.steps = paradigm.steps;
  }
  if (has_ablation) {
    if (run.kind == toString(ExperimentKind::AttackAblation)) record.steps = static_cast<long long>(ablation.samples.size());
    table += fmt::format("\n## Attack ablation (every query attacked; errors in {})\n\n", ds.unit_label) +
             writeAblationResults(run.output, ablation, ds.unit, ds.tolerance);
  }
  writeFileAtomic(run.output / "manifest.resolved.yaml", run.resolved_manifest);
  // Written last: its presence marks the run as finished.
  writeFileAtomic(run.output / "record.json", recordJson(record));
  std::error_code ec;
  fs::remove_all(partsDir(run), ec);  // everything in them is in the results now
  if (log) *log << "\n" << table << "\n" << fmt::format("  results in {} ({:.1f} s of work)\n", run.output.string(), record.seconds);
  return MergeOutcome::Merged;
}

}  // namespace advpr
