// Runs manifests: manifest -> dataset -> descriptors (cached) -> attacks ->
// matching -> detector -> navigator -> metrics -> results. One run per sweep
// point, each in its own folder; a finished run (record.json with
// "complete": true and the same manifest hash) is skipped on restart. Every
// run is planned as work units whose parts one writer merges, so one process,
// shards (--shard K/N) and MPI ranks give the same bytes.
#pragma once
#include "config/manifest.hpp"
#include "plugin/registry.hpp"

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace advpr {

// The part of a run's work one process does (docs/distributed.md): shard
// `index` (0-based) of `count`. The split changes who computes what, never
// the results.
struct ShardSpec {
  int index = 0;
  int count = 1;
};

struct RunOptions {
  std::vector<std::string> overrides;
  bool force = false;     // re-run finished runs
  bool multirun = false;  // -m: `key=a,b,c` overrides expand to one run per value (Hydra style)
  std::ostream* log = nullptr;     // progress and notes (the CLI: stderr)
  std::ostream* tables = nullptr;  // each finished run's tables (the CLI: stdout); null: the log
  ShardSpec shard;
  // Set by a launcher whose processes run together (MPI): called by every
  // process after planning and after computing its units. With it, shard 0
  // alone merges, once all have finished; without it, each process merges
  // every run whose parts are all present when it finishes its own.
  std::function<void()> barrier;
};

// Returns the output folder of every run (finished now or earlier).
std::vector<std::filesystem::path> runManifestFile(const std::filesystem::path& file, Registry& registry,
                                                   const RunOptions& options);
// `advpr merge`: the results of the shards' runs in `output` (the base
// output folder of their manifest, holding plan.json), with the parts found
// there and in `part_folders` (other shards' output folders, when they did
// not share a filesystem). Fails naming the parts still missing.
std::vector<std::filesystem::path> mergeShards(const std::filesystem::path& output,
                                               const std::vector<std::filesystem::path>& part_folders,
                                               std::ostream* log);

// What a manifest's plan costs, before anything runs (`advpr plan`, and
// scripts/slurm/submit.sh's default time limit): the runs' work units and
// their estimated compute at one thread, in total and for each of N shards.
struct PlanEstimate {
  std::size_t runs = 0, units = 0;
  double seconds = 0;
  std::vector<double> shard_seconds;
  std::vector<std::size_t> shard_units;
};
// Seconds per unit of the planner's cost model (a feature-space query step),
// measured on this project's 2-core machine (Nordland thumbnails, features
// cached): an estimate for time limits, not a promise.
constexpr double kSecondsPerCostUnit = 5e-6;
PlanEstimate estimatePlan(const std::filesystem::path& file, Registry& registry,
                          const std::vector<std::string>& overrides, bool multirun, int shards);

// Parses every sweep point and checks plugins, parameters and data paths
// without computing anything. Returns the number of runs it would make.
int validateManifestFile(const std::filesystem::path& file, Registry& registry,
                         const std::vector<std::string>& overrides, bool multirun = false);

// Trains the learned detectors of a manifest (first sweep point's settings
// with `overrides`); returns the model files written.
std::vector<std::filesystem::path> trainDetectorsFromManifest(const std::filesystem::path& file, Registry& registry,
                                                              const std::vector<std::string>& overrides,
                                                              std::ostream* log);

// SIGINT/SIGTERM stop a run at its next safe point (advpr/interrupt.hpp); a
// crash inside a plugin call names the plugin, its library and the call.
void installSignalHandlers();

// Fig. 2: the query image `query_index` and every image-space attack of the
// manifest applied to it at `fraction`, as one labelled grid image.
void writeAttackGrid(const std::filesystem::path& manifest, Registry& registry, const std::vector<std::string>& overrides,
                     int query_index, double fraction, const std::filesystem::path& out);

}  // namespace advpr
