// Internal to libadvpr_core: a manifest planned as work units. Every sweep
// point is a run; every run is cut into units -- blocks of trials per
// descriptor for the paradigm, one per descriptor for the ablation, one for a
// detector evaluation, as each study (run/studies/) plans them -- each with a
// cost estimate. The plan depends on the
// manifest and the data only (never on how many processes share it), so any
// split of its units over shards, MPI ranks or array tasks merges to the
// same results (docs/distributed.md). plan.json in the base output folder
// holds it, for `advpr merge`.
#pragma once
#include "describe/run_inputs.hpp"
#include "record/run_record.hpp"

#include "run/experiment.hpp"
#include "config/manifest.hpp"
#include "config/stage_inputs.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace advpr {

struct WorkUnit {
  std::string id;     // names its part file: "paradigm-d0-t0013-0026"
  std::string study;  // the study that plans, computes and merges it (run/study.hpp)
  int descriptor = -1;  // index into the run's descriptors; -1: all of them
  int begin = 0, end = 0;  // paradigm: trials [begin, end); ablation: its jobs [begin, end)
  double cost = 0;  // relative estimate: query steps x methods, x kImageStepCost in image space (run/study.hpp)
  // In a sweep, a unit of a study whose inputs no swept key changes
  // (Study::sharedInputs) is computed once for every point that agrees on
  // them: `shared` keys its one part (in the sweep's parts/ folder, not the
  // run's), `shared_owner` is the run that computes it (-1: this one).
  std::string shared;
  int shared_owner = -1;
};

ADVPR_JSON_FIELDS(WorkUnit, id, study, descriptor, begin, end, cost, shared, shared_owner)

// One sweep point: what executing and merging it needs, as data.
struct RunPlan {
  RunIdentity id;  // written into the run's record by the merge
  std::filesystem::path output;
  bool report = false;
  std::vector<std::string> descriptors;
  std::vector<WorkUnit> units;
  // Where the run's detectors train and are evaluated (docs/detectors.md); "" without detectors.
  std::string protocol;
  Json shapes = Json::object();  // per study: what its parts hold (Study::shape)
};

// How the plan was started, for the command that computes missing units.
struct PlanCommand {
  std::string manifest;                // absolute path
  std::vector<std::string> overrides;  // the user's key=value arguments
  bool multirun = false;
  int shards = 1;                      // N of --shard K/N (or MPI ranks)
};
ADVPR_JSON_FIELDS(PlanCommand, manifest, overrides, multirun, shards)
ADVPR_JSON_FIELDS(RunPlan, id, output, report, descriptors, units, protocol, shapes)

struct Plan {
  PlanCommand command;
  std::filesystem::path base_output;
  bool sweep = false;  // several runs: the base folder gets an overview report
  bool report = false;
  std::vector<RunPlan> runs;
};
ADVPR_JSON_FIELDS(Plan, command, base_output, sweep, report, runs)

// One descriptor group's inputs (descriptor -1: every descriptor), cut and
// filled once when the run is planned: the stages below run/ take these, never the Manifest.
struct GroupInputs {
  Manifest manifest;  // the run's, cut to the group's descriptor (its detectors' model files its own): for its studies
  DescribeInputs describe;             // describing, defending, attacking
  DetectorStageInputs detector_stage;  // fitting and training the methods' detectors
};

// In memory beside the plan: the parsed manifest of each run, for executing it.
struct PreparedRun {
  Manifest manifest;
  ListedData listed;  // the dataset, and its content (part of inputs_hash; keys the feature cache)
  std::vector<GroupInputs> groups;  // [descriptor + 1]
  const GroupInputs& group(int descriptor) const { return groups.at(static_cast<std::size_t>(descriptor + 1)); }
};

struct PlannedManifest {
  Plan plan;
  std::vector<PreparedRun> prepared;  // per run
};
PlannedManifest planManifest(const std::filesystem::path& file, Registry& registry,
                             const std::vector<std::string>& overrides, bool multirun);

std::string planJson(const Plan& plan);
Plan readPlan(const std::filesystem::path& plan_file);
std::filesystem::path planFile(const std::filesystem::path& base_output);

// The units shard `index` of `count` runs, as (run, unit) indices: contiguous
// stretches of the plan with equal shares of the estimated cost, so a shard
// mostly needs the features of few descriptors.
std::vector<std::pair<std::size_t, std::size_t>> unitsOfShard(const Plan& plan, int index, int count);

std::filesystem::path partsDir(const RunPlan& run);
// A unit's part: parts/ of its run, or of the sweep's base folder for a shared unit.
std::filesystem::path partFile(const RunPlan& run, const WorkUnit& unit);
// The configuration and inputs a unit's part must have been computed from:
// the run's result and inputs hashes, or a shared unit's own key for both.
std::pair<std::string, std::string> partIdentity(const RunPlan& run, const WorkUnit& unit);
// Is `unit` a copy of a shared unit whose owner run, not finished yet, will
// compute it? (Then no other run computes it; a finished owner's is recomputed where missing.)
bool ownerComputes(const Plan& plan, const WorkUnit& unit);
// Once every run of the sweep is finished: its shared parts (and the base parts/ folder, if that empties it).
void removeSharedParts(const Plan& plan);

// Is the run's folder finished with this configuration and these inputs?
// OlderVersion: finished by an advpr that recorded no result_hash (before
// issue 24): run again, as an unfinished run is, not refused as another configuration.
// Same: finished with these inputs and every result file its studies write still there (a deleted
// trials.csv made a "finished" run that was skipped); ResultFileMissing names nothing, the log does.
enum class Finished { No, Same, StaleInputs, OtherConfiguration, OlderVersion, ResultFileMissing };
Finished finishedRun(const RunPlan& run);
// The first result file a finished run's studies write that is not in its folder ("" when all are).
std::string missingResultFile(const RunPlan& run);

}  // namespace advpr
