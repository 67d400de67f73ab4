#include <advpr/image_io.hpp>
#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/feature_io.hpp>
#include <advpr/hash.hpp>
#include <advpr/interrupt.hpp>
#include <advpr/plugin_kinds.hpp>

#include "loop/detector_stage.hpp"
#include "loop/paradigm.hpp"
#include "metrics/metrics.hpp"
#include "plugin/call_guard.hpp"
#include "plugin/plugin_use.hpp"
#include "results/results.hpp"
#include "run/execute.hpp"
#include "run/experiment.hpp"
#include "run/merge.hpp"
#include "run/output_folder.hpp"
#include "run/part_check.hpp"
#include "run/plan.hpp"
#include "run/unit_queue.hpp"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <set>

namespace advpr {

namespace fs = std::filesystem;

void installSignalHandlers() {
  installInterruptHandlers();
  installCrashHandlers();
}

namespace {

void announceFinished(const RunPlan& run, Finished finished, const RunOptions& options) {
  if (finished == Finished::OtherConfiguration && !options.force)
    fail("{} already holds the finished results of a different configuration (its record.json has another "
         "result_hash); choose another output=..., or pass --force to replace them",
         run.output.string());
  if (finished == Finished::StaleInputs && options.log)
    *options.log << fmt::format("re-running {}: its data or plugin files changed since it finished\n",
                                run.output.string());
  if (finished == Finished::ResultFileMissing && options.log)
    *options.log << fmt::format("re-running {}: its {} is missing (the rest of its results are rewritten)\n",
                                run.output.string(), missingResultFile(run));
  if (finished == Finished::OlderVersion && options.log)
    *options.log << fmt::format("re-running {}: an older advpr finished it (its record has no result_hash)\n",
                                run.output.string());
}

// --force: the run starts over (its record, parts and result files go; nothing else in its folder).
void clearRun(const RunPlan& run) { clearResultFiles(run.output); }

bool allFinished(const Plan& plan) {
  return std::all_of(plan.runs.begin(), plan.runs.end(),
                     [](const RunPlan& r) { return finishedRun(r) == Finished::Same; });
}

void checkShardOptions(const RunOptions& options) {
  const ShardSpec& shard = options.shard;
  if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count)
    fail("shard {} of {} does not exist: --shard K/N takes 1 <= K <= N", shard.index + 1, shard.count);
  if (shard.count > 1 && options.force && !options.barrier)
    fail("--force with --shard: shards start at different times, so none may clear the others' work; remove the "
         "output folder instead, or use --force under mpirun");
}

// The plan, with finished runs announced (and cleared with --force), written
// to plan.json -- the same bytes from every shard -- before any unit runs.
// `claim` takes the output folder for this process from here to its last write.
PlannedManifest planRuns(const fs::path& file, Registry& registry, const RunOptions& options,
                         std::optional<OutputClaim>& claim) {
  PlannedManifest planned = planManifest(file, registry, options.overrides, options.multirun);
  const Plan& plan = planned.plan;
  std::vector<fs::path> caches;  // a cache_dir inside the output folder is advpr's own
  for (const auto& prepared : planned.prepared) caches.push_back(fs::absolute(prepared.manifest.cache_dir));
  claim.emplace(plan.base_output, options.shard.count > 1, options.force, caches);
  for (const auto& run : plan.runs) checkOutputFolder(run.output);
  for (const auto& run : plan.runs) announceFinished(run, finishedRun(run), options);
  if (options.shard.index == 0 && options.force)
    for (const auto& run : plan.runs) {
      clearRun(run);
      std::error_code ec;
      for (const auto& unit : run.units)
        if (!unit.shared.empty()) fs::remove(partFile(run, unit), ec);  // computed again, as the run's own
    }
  planned.plan.command = {fs::absolute(file).lexically_normal().string(), options.overrides, options.multirun,
                          options.shard.count};
  ensureDirectory(plan.base_output, "output folder");
  // Written once: a shard that finds the same plan leaves it (no last-writer race, no rewrite per task).
  const fs::path plan_file = planFile(plan.base_output);
  const std::string text = planJson(plan);
  std::error_code ec;
  if (!fs::exists(plan_file, ec) || readFile(plan_file) != text) writeFileAtomic(plan_file, text);
  if (options.barrier && options.shard.index == 0) UnitQueue(plan.base_output).reset();
  if (options.barrier) options.barrier();
  return planned;
}

// This shard's units of each run.
std::vector<std::vector<std::size_t>> unitsOfThisShard(const Plan& plan, const ShardSpec& shard, std::ostream* log) {
  std::vector<std::vector<std::size_t>> mine(plan.runs.size());
  std::size_t count = 0, total = 0;
  for (const auto& [r, u] : unitsOfShard(plan, shard.index, shard.count)) {
    mine[r].push_back(u);
    ++count;
  }
  for (const auto& r : plan.runs) total += r.units.size();
  if (log && shard.count > 1)
    *log << fmt::format("shard {}/{}: {} of {} work units\n", shard.index + 1, shard.count, count, total);
  return mine;
}

// Under MPI, after every rank computed its units: shard 0 merges every run.
bool mergeAfterBarrier(const Plan& plan, const RunOptions& options) {
  options.barrier();
  if (options.shard.index != 0) return false;
  bool merged_any = false;
  std::vector<std::pair<std::size_t, MissingPart>> missing;
  for (std::size_t r = 0; r < plan.runs.size(); ++r) {
    std::vector<MissingPart> absent;
    if (mergeRun(plan.runs[r], options.log, &absent, options.tables) == MergeOutcome::Merged) {
      merged_any = true;
      reportMerged(plan.runs[r], options.log);
    }
    for (auto& m : absent) missing.emplace_back(r, std::move(m));
  }
  if (!missing.empty()) failMissing(plan, plan.base_output, missing, false);
  return merged_any;
}

}  // namespace

namespace {

// Under MPI: every rank takes the next unit from the shared queue until it is empty.
void computeFromQueue(const PlannedManifest& planned, Registry& registry, const RunOptions& options) {
  const Plan& plan = planned.plan;
  const auto order = queueOrder(plan);
  const UnitQueue queue(plan.base_output);
  UnitExecutor executor(registry, options.log);
  std::vector<bool> opened(plan.runs.size(), false);
  const auto checkSignals = [](int, int) { checkInterrupt(); };
  try {
    for (std::size_t i = queue.take(); i < order.size(); i = queue.take()) {
      const auto [r, u] = order[i];
      const RunPlan& run = plan.runs[r];
      if (finishedRun(run) == Finished::Same || ownerComputes(plan, run.units[u]) ||
          validPart(run, run.units[u], options.log))
        continue;
      if (!opened[r]) {
        registry.loadDefault(planned.prepared[r].manifest.plugin_path);
        ensureDirectory(run.output, "output folder");
        opened[r] = true;
      }
      executor.compute(run, planned.prepared[r], run.units[u], checkSignals);
      if (options.log)
        *options.log << fmt::format("  rank {}/{}: {}{} done ({} of {} units handed out)\n", options.shard.index + 1,
                                    options.shard.count, plan.sweep ? run.output.filename().string() + "/" : "",
                                    run.units[u].id, i + 1, order.size());
    }
  } catch (const Interrupted&) {
    if (options.log)
      *options.log << fmt::format("\ninterrupted: the {} work units this rank finished were kept; run the same "
                                  "command again to compute the rest\n", executor.computed());
    throw;
  }
}

// Without a barrier (one process, or one of N shards): this shard's units of
// each run, then each run whose parts are all present is merged.
bool computeShard(const PlannedManifest& planned, Registry& registry, const RunOptions& options) {
  const Plan& plan = planned.plan;
  const ShardSpec& shard = options.shard;
  const bool sharded = shard.count > 1;
  const auto mine = unitsOfThisShard(plan, shard, options.log);
  bool merged_any = false;
  std::vector<std::string> waiting;
  std::vector<std::pair<std::size_t, MissingPart>> unusable;
  // The whole of this process's work over every run of the sweep, for one overall ETA.
  double total_cost = 0;
  std::vector<bool> finished(plan.runs.size());
  for (std::size_t r = 0; r < plan.runs.size(); ++r) {
    finished[r] = finishedRun(plan.runs[r]) == Finished::Same;
    if (!finished[r])
      for (std::size_t u : mine[r]) total_cost += plan.runs[r].units[u].cost;
  }
  WorkProgress work(total_cost);
  for (std::size_t r = 0; r < plan.runs.size(); ++r) {
    const RunPlan& run = plan.runs[r];
    if (finished[r]) {
      if (options.log && !sharded) *options.log << fmt::format("skipping finished run {}{}\n", run.output.string(),
                                                               run.id.sweep_point.empty() ? "" : " (" + run.id.sweep_point + ")");
      std::error_code ec;
      if (!sharded && run.report && options.log && !fs::exists(run.output / "report" / "report.html", ec))
        renderReport(run.output, *options.log);  // an interrupted report is rebuilt
      continue;
    }
    if (options.log && plan.sweep && !mine[r].empty())
      *options.log << fmt::format("[sweep {}/{}] {}\n", r + 1, plan.runs.size(), run.id.sweep_point);
    std::vector<std::size_t> units;  // a shared unit is computed by its owner run
    for (std::size_t u : mine[r])
      if (!ownerComputes(plan, run.units[u])) units.push_back(u);
    executeUnits(run, planned.prepared[r], units, registry, options.log, &work);
    std::vector<MissingPart> missing;
    const MergeOutcome outcome = mergeRun(run, options.log, &missing, options.tables);
    if (outcome == MergeOutcome::Merged) {
      merged_any = true;
      reportMerged(run, options.log);
    }
    if (outcome == MergeOutcome::MissingParts) waiting.push_back(run.output.string());
    // A part that was there but unusable is never something to wait for, and
    // one process alone has no other shard to wait for: either fails the run.
    for (auto& part : missing)
      if (!sharded || !part.problem.empty()) unusable.emplace_back(r, std::move(part));
  }
  if (!unusable.empty()) failMissing(plan, plan.base_output, unusable, sharded);
  if (!waiting.empty() && options.log)
    *options.log << fmt::format("shard {}/{} done; {} run(s) wait for other shards' parts ({}). The last shard to "
                                "finish merges them, or run: advpr merge {}\n",
                                shard.index + 1, shard.count, waiting.size(), fmt::join(waiting, ", "),
                                plan.base_output.string());
  return merged_any;
}

}  // namespace

std::vector<fs::path> runManifestFile(const fs::path& file, Registry& registry, const RunOptions& options) {
  checkShardOptions(options);
  std::optional<OutputClaim> claim;  // held until the last write (the sweep's overview included)
  PlannedManifest planned = planRuns(file, registry, options, claim);
  const Plan& plan = planned.plan;
  bool merged_any = false;
  if (options.barrier) {
    computeFromQueue(planned, registry, options);
    merged_any = mergeAfterBarrier(plan, options);
    if (options.shard.index != 0) return {};
    UnitQueue(plan.base_output).remove();
  } else {
    merged_any = computeShard(planned, registry, options);
  }
  if (plan.sweep) removeSharedParts(plan);
  // A sweep also gets an overview page (metric vs swept value) in its base folder.
  if (plan.sweep && plan.report && options.log && merged_any && allFinished(plan))
    renderReport(plan.base_output, *options.log);
  checkInterrupt();  // a signal while the report rendered: the results are complete, the run still ends as interrupted
  std::vector<fs::path> outputs;
  for (const auto& run : plan.runs) outputs.push_back(run.output);
  return outputs;
}

PlanEstimate estimatePlan(const fs::path& file, Registry& registry, const std::vector<std::string>& overrides,
                          bool multirun, int shards) {
  if (shards < 1) fail("--shards {}: give a number of shards of at least 1", shards);
  const Plan plan = planManifest(file, registry, overrides, multirun).plan;
  PlanEstimate e;
  e.runs = plan.runs.size();
  for (const auto& run : plan.runs)
    for (const auto& unit : run.units) {
      ++e.units;
      e.seconds += unit.cost * kSecondsPerCostUnit;
    }
  for (int k = 0; k < shards; ++k) {
    double seconds = 0;
    const auto mine = unitsOfShard(plan, k, shards);
    for (const auto& [r, u] : mine) seconds += plan.runs[r].units[u].cost * kSecondsPerCostUnit;
    e.shard_seconds.push_back(seconds);
    e.shard_units.push_back(mine.size());
  }
  return e;
}

std::vector<fs::path> trainDetectorsFromManifest(const fs::path& file, Registry& registry,
                                                 const std::vector<std::string>& overrides, std::ostream* log) {
  const Manifest m = loadManifest(file, overrides);
  registry.loadDefault(m.plugin_path);
  if (log) *log << fmt::format("advpr train-detector {}\n", m.name);
  const ThreadLimit threads(m.threads);
  const ImagePixelBudget pixels(m.dataset.max_pixels);
  const RunInputs inputs = loadRunInputs(registry, describeInputsOf(m), log);
  return trainDetectors(registry, detectorStageInputsOf(m), inputs, log);
}

namespace {
// Every plugin entry built as its interface: constructors run and parameters
// checked, nothing fitted (validate); an attack also checked to work in attacks.space.
void buildEveryPlugin(const Registry& registry, const Manifest& m) {
  forEachPluginUse(m, [&](PluginKind kind, const PluginUse& use) {
    withPluginInterface(kind, [&](auto tag) {
      using Interface = typename decltype(tag)::type;
      if constexpr (std::is_same_v<Interface, Attack>) buildAttack(registry, use, m.attacks.space);
      else build<Interface>(registry, use);
    });
  });
}
}  // namespace

int validateManifestFile(const fs::path& file, Registry& registry, const std::vector<std::string>& overrides,
                         bool multirun) {
  // The runs `advpr run` would make of the same command line.
  const SweptManifest swept = sweepManifests(file, overrides, multirun);
  for (const auto& run : swept.runs) {
    registry.loadDefault(run.manifest.plugin_path);
    buildEveryPlugin(registry, run.manifest);
    loadDataset(run.manifest.dataset);
    if (run.manifest.dataset.hasCalibration()) loadCalibrationDataset(run.manifest.dataset);  // run refuses a missing one too
    for (const auto& environment : run.manifest.calibration.environments) loadDataset(loadManifest(environment).dataset);
  }
  return static_cast<int>(swept.runs.size());
}

}  // namespace advpr
