// The command line's usage and per-command help texts (advpr --help, advpr COMMAND --help).
#pragma once

namespace advpr_cli {

inline constexpr const char* kUsage = R"(advpr -- adversarial attacks and detection in visual place recognition

usage: advpr <command> [arguments]

commands:
  run MANIFEST [key=value ...] [--force] [-m] [--shard K/N] [--db[=FILE]]
                                           run an experiment (every sweep point), or one shard of it
  merge OUT [PART_FOLDER ...]              merge the shards' parts into OUT's results
  validate MANIFEST [key=value ...]        check a manifest, its plugins, parameters and data
  plan MANIFEST [key=value ...] [--shards N]
                                           its work units and estimated compute, per shard
  train-detector MANIFEST [key=value ...]  train the manifest's learned detectors on its calibration split
  plugins [KIND]                           list loaded plugins (of one kind), their parameters and origin
  check-plugin LIB.so|FILE.py              run the conformance suite on a plugin library or script
  stream MANIFEST --input VIDEO|FOLDER|-   the live pipeline on frames arriving one at a time (JSON lines)
  db add|list|query|report ...             the results database across studies (advpr db --help)
  report RESULTS_DIR                       render figures, tables and report.html
  generate-route DIR [frames=N] [seed=S]   write the synthetic route of the default experiment
  attack-grid MANIFEST OUT.png [query=N] [fraction=F] [key=value ...]
                                           Fig. 2: a query image under every image attack

'advpr <command> --help' describes one command. Plugins are loaded from
<prefix>/lib/advpr/plugins, $ADVPR_PLUGIN_PATH (':'-separated) and the
manifest's plugin_path.
)";
inline constexpr const char* kRunHelp = R"(usage: advpr run MANIFEST [key.path=value ...] [--force] [-m] [--shard K/N] [--db[=FILE]]

Runs the experiment a manifest declares, once per point of its sweep block,
writing results (CSV, JSON, Markdown tables, record.json with seed, version,
host and timing) into its output folder, then the report. Overrides replace
manifest values, Hydra-style: trials=10 seed=3
methods.aad_75.detector.params.tp=0.8 (list items by index or name).
With -m (--multirun), key=a,b,c runs once per value (a sweep; runs in
OUTPUT/run000, run001, ...), e.g. -m methods.aad_75.detector.params.tp=0.6,0.75,0.9.
A run whose record.json says it finished with the same resolved manifest and
inputs is skipped; --force runs it again (and may replace another
configuration's results in the same folder).

Every run is planned as work units (blocks of trials per descriptor, ...).
--shard K/N computes the K-th of N cost-balanced parts of them (1 <= K <= N)
and writes each unit's part under <run>/parts/; the shard that completes a
run's parts merges it (or `advpr merge OUT`), giving the same bytes as one
process. Under `mpirun -n N` (built with MPI) rank r is shard r+1 of N and
rank 0 merges. docs/distributed.md: MPI, SLURM arrays, shared caches.
--db adds the finished runs to the results database (advpr db --help).
)";
inline constexpr const char* kMergeHelp = R"(usage: advpr merge OUT [PART_FOLDER ...]

Writes the results of a sharded run: OUT is the manifest's output folder
(holding plan.json, written by the first shard). Parts are read from OUT
and, when shards wrote to separate folders (no shared filesystem, other
paths, caches or thread counts), from each PART_FOLDER (another shard's
output folder, same layout). Every part is checked first: a damaged,
truncated, foreign or mislabelled one is set aside (OUT/parts/rejected/) and
a usable copy from a PART_FOLDER takes its place. Fails naming each unit
still missing, why, the shard that owns it and the command that computes it
again; finished runs are left as they are.
)";
inline constexpr const char* kPlanHelp = R"(usage: advpr plan MANIFEST [key.path=value ...] [-m] [--shards N]

Plans the manifest as `run` would (every plugin and the data checked) and
prints its work units and their estimated compute at one thread, in total and
for each of N shards, from the planner's cost model at this project's
measured speed (features cached; describing traverses with a CNN comes on
top). The last line, slurm_time=H:MM:SS, is a SLURM time limit for the
largest shard: three times its estimate, at least 10 minutes
(scripts/slurm/submit.sh uses it when no --time is given). Writes nothing.
)";
inline constexpr const char* kValidateHelp = R"(usage: advpr validate MANIFEST [key.path=value ...]

Parses the manifest (and every sweep point), checks each plugin exists and
its parameters are valid, and that the data set loads. Computes nothing.
)";
inline constexpr const char* kTrainHelp = R"(usage: advpr train-detector MANIFEST [key.path=value ...]

Trains every learned detector (integrity_monitor, image_statistics, ...)
that the manifest's methods use, once per descriptor, on clean and attacked
examples of the calibration split (calibration: share, block, passes) made
by the manifest's attacks. Each model is written to the detector's `model`
parameter, or to <output>/detectors/<method>--<descriptor>.yml, and records
its training data, split and seed. `advpr run` trains missing or outdated
models by itself; this command retrains them.
)";
inline constexpr const char* kCheckHelp = R"(usage: advpr check-plugin LIB.so|FILE.py

Loads one plugin library (yours, built against the installed advpr) or one
plugin script (a .py file, docs/python.md) and runs
the conformance suite on every plugin it registers: parameters checked on
construction, determinism for a seed, and its kind's contract (an attack
changes exactly the locations it reports and never the reference; a
detector's scores are finite and reproduced by a clone; a navigator picks
declared states; a descriptor gives one finite row per frame). Exit status 0
when all conform, 1 otherwise.
)";
inline constexpr const char* kPluginsHelp = R"(usage: advpr plugins [descriptor|attack|detector|navigator|defence|matcher]

Lists every plugin found on the plugin path: kind, name, summary, each
parameter with its type, default and range, and the library it came from.
)";
inline constexpr const char* kReportHelp = R"(usage: advpr report RESULTS_DIR

Renders Fig. 3-6 style figures (PNG and SVG), Tables I/II (Markdown, CSV)
and report.html from a results folder, with /usr/bin/python3 and matplotlib
(override with ADVPR_PYTHON). Missing results are listed, not fatal.
)";
inline constexpr const char* kGridHelp = R"(usage: advpr attack-grid MANIFEST OUT.png [query=N] [fraction=F] [key=value ...]

Writes a Fig. 2-style grid: query N of the manifest's dataset (default 0),
then the image under every attack of attacks.list at share F (default 0.4),
each tile labelled with the attack's name. Other key=value are overrides.
)";
inline constexpr const char* kGenerateHelp = R"(usage: advpr generate-route DIR [frames=N] [seed=S]

Writes a deterministic synthetic route (reference and query images) used by
the bundled default experiment, so it runs without external data.
)";

}  // namespace advpr_cli
