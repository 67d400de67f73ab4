#include "config/manifest_yaml.hpp"
#include "config/yaml_reader.hpp"
#include "loop/detector_stage.hpp"
#include "plugin/call_guard.hpp"
#include "run/execute.hpp"
#include "run/merge.hpp"
#include "run/plan.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/experiment.hpp>
#include <advpr/plugin_use.hpp>
#include <advpr/feature_io.hpp>
#include <advpr/hash.hpp>
#include <advpr/interrupt.hpp>
#include <advpr/metrics.hpp>
#include <advpr/paradigm.hpp>
#include <advpr/results.hpp>

#include <algorithm>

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
         "manifest_hash); choose another output=..., or pass --force to replace them",
         run.output.string());
  if (finished == Finished::StaleInputs && options.log)
    *options.log << fmt::format("re-running {}: its data or plugin files changed since it finished\n",
                                run.output.string());
}

// --force: the run starts over (its record and any parts go).
void clearRun(const RunPlan& run) {
  std::error_code ec;
  fs::remove(run.output / "record.json", ec);
  fs::remove_all(partsDir(run), ec);
}

bool allFinished(const Plan& plan) {
  return std::all_of(plan.runs.begin(), plan.runs.end(),
                     [](const RunPlan& r) { return finishedRun(r) == Finished::Same; });
}

void reportMerged(const RunPlan& run, std::ostream* log) {
  if (run.report && log) renderReport(run.output, *log);
  checkInterrupt();  // a signal during the report: this run's results are complete, stop before the next
}

}  // namespace

namespace {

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
PlannedManifest planRuns(const fs::path& file, Registry& registry, const RunOptions& options) {
  PlannedManifest planned = planManifest(file, registry, options.overrides, options.multirun);
  const Plan& plan = planned.plan;
  for (const auto& run : plan.runs) announceFinished(run, finishedRun(run), options);
  if (options.shard.index == 0 && options.force)
    for (const auto& run : plan.runs) clearRun(run);
  ensureDirectory(plan.base_output, "output folder");
  writeFileAtomic(planFile(plan.base_output), planJson(plan));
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
  std::vector<std::string> missing;
  for (const auto& run : plan.runs)
    if (mergeRun(run, options.log, &missing) == MergeOutcome::Merged) {
      merged_any = true;
      reportMerged(run, options.log);
    }
  if (!missing.empty())
    fail("after every rank finished, {} work units have no part ({}); re-run to compute them", missing.size(),
         fmt::join(missing, ", "));
  return merged_any;
}

}  // namespace

std::vector<fs::path> runManifestFile(const fs::path& file, Registry& registry, const RunOptions& options) {
  checkShardOptions(options);
  const ShardSpec& shard = options.shard;
  const bool sharded = shard.count > 1;
  PlannedManifest planned = planRuns(file, registry, options);
  const Plan& plan = planned.plan;
  const auto mine = unitsOfThisShard(plan, shard, options.log);
  bool merged_any = false;
  std::vector<std::string> waiting;
  for (std::size_t r = 0; r < plan.runs.size(); ++r) {
    const RunPlan& run = plan.runs[r];
    if (finishedRun(run) == Finished::Same) {
      if (options.log && !sharded) *options.log << fmt::format("skipping finished run {} ({})\n", run.output.string(), run.id.sweep_point);
      std::error_code ec;
      if (!sharded && run.report && options.log && !fs::exists(run.output / "report" / "report.html", ec))
        renderReport(run.output, *options.log);  // an interrupted report is rebuilt
      continue;
    }
    if (options.log && plan.sweep && !mine[r].empty())
      *options.log << fmt::format("[sweep {}/{}] {}\n", r + 1, plan.runs.size(), run.id.sweep_point);
    executeUnits(run, planned.prepared[r], mine[r], registry, options.log);
    if (options.barrier) continue;  // shard 0 merges after everyone is done
    const MergeOutcome outcome = mergeRun(run, options.log);
    if (outcome == MergeOutcome::Merged) {
      merged_any = true;
      reportMerged(run, options.log);
    }
    if (outcome == MergeOutcome::MissingParts) waiting.push_back(run.output.string());
  }
  if (options.barrier) {
    merged_any = mergeAfterBarrier(plan, options);
    if (shard.index != 0) return {};
  }
  if (!waiting.empty() && options.log)
    *options.log << fmt::format("shard {}/{} done; {} run(s) wait for other shards' parts ({}). The last shard to "
                                "finish merges them, or run: advpr merge {}\n",
                                shard.index + 1, shard.count, waiting.size(), fmt::join(waiting, ", "),
                                plan.base_output.string());
  // A sweep also gets an overview page (metric vs swept value) in its base folder.
  if (plan.sweep && plan.report && options.log && merged_any && allFinished(plan))
    renderReport(plan.base_output, *options.log);
  std::vector<fs::path> outputs;
  for (const auto& run : plan.runs) outputs.push_back(run.output);
  return outputs;
}

std::vector<fs::path> mergeShards(const fs::path& output, const std::vector<fs::path>& part_folders, std::ostream* log) {
  fs::path plan_path = planFile(output);
  std::error_code ec;
  for (const auto& folder : part_folders)
    if (!fs::exists(plan_path, ec) && fs::exists(planFile(folder), ec)) {
      ensureDirectory(output, "output folder");
      writeFileAtomic(plan_path, readFile(planFile(folder)));
    }
  Plan plan = readPlan(plan_path);
  std::vector<std::string> missing;
  std::vector<fs::path> outputs;
  bool merged_any = false;
  for (auto& run : plan.runs) {
    // The plan names folders as the shards saw them; here they sit under `output`.
    fs::path rel = run.output.lexically_relative(plan.base_output);
    if (rel.empty() || *rel.begin() == "..") rel = ".";
    run.output = (output / rel).lexically_normal();
    for (const auto& folder : part_folders) {
      const fs::path from = (folder / rel).lexically_normal();
      for (const char* sub : {"parts", "detectors"}) {
        if (!fs::is_directory(from / sub, ec) || fs::equivalent(from, run.output, ec)) continue;
        for (const auto& entry : fs::recursive_directory_iterator(from / sub)) {
          if (!entry.is_regular_file() || entry.path().extension() == ".lock") continue;
          const fs::path target = run.output / sub / fs::relative(entry.path(), from / sub);
          if (fs::exists(target, ec)) continue;
          ensureDirectory(target.parent_path(), "output folder");
          writeFileAtomic(target, readFile(entry.path()));
        }
      }
    }
    const MergeOutcome outcome = mergeRun(run, log, &missing);
    if (outcome == MergeOutcome::Merged) {
      merged_any = true;
      reportMerged(run, log);
    }
    if (outcome == MergeOutcome::AlreadyFinished && log)
      *log << fmt::format("{} is merged already\n", run.output.string());
    outputs.push_back(run.output);
  }
  if (!missing.empty())
    fail("cannot merge {}: {} work units have no part ({}); run the shards that own them (advpr run ... --shard K/N "
         "resumes), or pass the output folders that hold their parts",
         output.string(), missing.size(), fmt::join(missing, ", "));
  if (plan.sweep && plan.report && log && merged_any) renderReport(output, *log);
  return outputs;
}

std::vector<fs::path> trainDetectorsFromManifest(const fs::path& file, Registry& registry,
                                                 const std::vector<std::string>& overrides, std::ostream* log) {
  const Manifest m = parseManifest(loadManifestYaml(file, overrides), file);
  registry.loadDefault(m.plugin_path);
  if (log) *log << fmt::format("advpr train-detector {}\n", m.name);
  const RunInputs inputs = loadRunInputs(registry, m, log);
  return trainDetectors(registry, m, inputs, log);
}

int validateManifestFile(const fs::path& file, Registry& registry, const std::vector<std::string>& overrides) {
  YAML::Node root = loadManifestYaml(file, overrides);
  const auto points = expandSweep(root, file);
  for (const auto& point : points) {
    auto all = overrides;
    all.insert(all.end(), point.overrides.begin(), point.overrides.end());
    const Manifest m = parseManifest(loadManifestYaml(file, all), file);
    registry.loadDefault(m.plugin_path);
    for (const auto& d : m.descriptors) {
      build<Descriptor>(registry, PluginKind::Descriptor, d);
      if (d.defence) build<Defence>(registry, PluginKind::Defence, *d.defence);
    }
    buildAttacks(registry, m);
    checkMethods(registry, m);
    loadDataset(m.dataset);
  }
  return static_cast<int>(points.size());
}

}  // namespace advpr
