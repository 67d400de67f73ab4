// Manifests: YAML files declaring an experiment. parseManifest() checks every
// key: unknown keys, wrong types and out-of-range values are errors naming the
// file, line and key. Plugin parameters are checked against the plugins'
// declared specs when the experiment is built (see experiment.hpp). YAML
// itself stays inside the kernel (config/manifest_yaml.hpp).
#pragma once
#include <advpr/attack_space.hpp>
#include <advpr/enum_names.hpp>
#include <advpr/params.hpp>
#include <advpr/threat_model.hpp>
#include <advpr/plugin.hpp>

#include "data/dataset.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace advpr {

struct PluginUse {
  std::string plugin;  // registered plugin name
  std::string label;   // name in results (defaults to the plugin name)
  std::map<std::string, ParamValue> params;
  std::string where;   // "file:line key" for error messages
  std::string plugin_where;                          // where `plugin:` was written (a file line, or an override)
  std::map<std::string, std::string> param_where;   // where each given parameter was written
  std::filesystem::path base_dir;  // folder of the file that wrote the params, for path parameters
  std::map<std::string, std::filesystem::path> param_dirs;  // per parameter (an override may set one)
  // Descriptor entries only: the defence every query goes through before VPR
  // uses it (and the reference, where the defence says so); null: none.
  std::shared_ptr<const PluginUse> defence;
  // Attack entries only (advpr/threat_model.hpp): what the attacker knows,
  // and how many probes of the deployed robot it may make per attacked step.
  ThreatModel threat_model = ThreatModel::Oblivious;
  int query_budget = 0;
  // The parameters validated, typed and with paths made absolute, set once
  // when the run is planned (resolvePluginUses, plugin/plugin_use.hpp), with
  // what they were resolved from: an entry whose plugin, params or folders
  // changed since is resolved again (it cannot read a stale resolution).
  struct Resolution {
    std::string from;  // resolutionKey() of the entry when it was resolved
    Params params;
  };
  std::shared_ptr<const Resolution> resolved;
};
// What an entry's resolution depends on: its plugin, parameters and the folders paths are read against.
std::string resolutionKey(const PluginUse& use);

struct StateSpec {
  std::string name;
  int advance = 1;  // query frames advanced per step in this state
};

// What the robot uses as its position when the detector rejects the VPR estimate.
enum class RejectedEstimate {
  DeadReckoning,  // last accepted estimate + odometry driven since (drifting, see OdometrySpec)
  HoldLast,       // last accepted estimate, no odometry
  Accept,         // ignore the detector: use the VPR estimate anyway
  Exclude,        // no estimate: the step is left out of the errors (excluded_share reports how many)
};
const char* toString(RejectedEstimate mode);
// How each zone's safe state is drawn per trial (docs/paradigm.md).
enum class ZoneAllocation {
  Independent,  // each zone's safe state uniformly at random: counts only roughly equal (the paper)
  Balanced,     // counts differ by at most one, shuffled
};
const char* toString(ZoneAllocation mode);

// Dead-reckoning error model. The measured advance of a step of true length d
// is d * (1 + scale_error + jitter_k): scale_error ~ N(0, drift^2) once per
// trial (wheel-radius / calibration error: the error's standard deviation
// grows linearly with the distance driven, `drift` of it), jitter_k ~
// N(0, jitter^2) per step (slip; grows with the square root). Both are common
// random numbers: every method of a trial sees the same odometry at a place.
// `source: recorded` instead reads the odometer the query traverse recorded
// (a ROS bag's odometry topic, dataset.query.odometry_topic): the same
// readings every trial, drift and all, as the robot's wheels measured them.
struct OdometrySpec {
  double drift = 0.05;
  double jitter = 0.1;
  bool recorded = false;
};

// How the robot really moves (docs/paradigm.md, "Motion"). A step of
// commanded advance a (the state's `advance`, in query frames) moves it by
// a * max(0.1, 1 + speed_error + segment_error_k) frames: speed_error ~
// N(0, speed^2) once per trial (the speed controller's bias: load, tyre
// wear, a miscalibrated wheel radius), segment_error_k ~ N(0, segment^2) per
// step (slip, terrain, acceleration). The camera delivers the query frame
// nearest the true position, so frames may repeat or be skipped; the odometer
// measures the true motion (OdometrySpec). Both zero: the paper's exact
// motion, where the commanded advances are the frame index.
struct MotionSpec {
  double speed = 0.05;
  double segment = 0.2;
  bool exact() const { return speed == 0 && segment == 0; }
};

struct ScenarioSpec {
  int zones = 10;
  std::vector<StateSpec> states{{"slow", 1}, {"fast", 2}};
  std::string initial_state = "fast";
  double attack_probability_safe = 0.1;
  double attack_probability_unsafe = 0.7;
  RejectedEstimate rejected_estimate = RejectedEstimate::DeadReckoning;
  ZoneAllocation zone_allocation = ZoneAllocation::Independent;
  OdometrySpec odometry;
  MotionSpec motion;
  // Does the robot know where on the route it starts? If not (the default:
  // VPR is its only absolute fix), its position before the first accepted
  // estimate is the median of a uniform prior over the rest of the route.
  bool start_known = false;
  // Index of initial_state in states (parseScenario checks it is one of them).
  int initialStateIndex() const {
    for (std::size_t s = 0; s < states.size(); ++s)
      if (states[s].name == initial_state) return static_cast<int>(s);
    return 0;
  }
};

struct AttackSpec {
  AttackSpace space = AttackSpace::Feature;  // Feature or Image (attacks.space)
  double fraction_min = 0.1, fraction_max = 0.5;
  std::vector<PluginUse> list;
};

struct MethodSpec {
  std::string name;
  std::optional<PluginUse> detector;
  PluginUse navigator;
  // What turns the distance rows into a place estimate; none: single-image
  // nearest neighbour (what the `nearest` matcher plugin also does).
  std::optional<PluginUse> matcher;
  // This method's queries go through a defence (every descriptor is described
  // through it for this method alone, as a descriptor entry's `defence:` does
  // for every method); none: the descriptors as listed.
  std::optional<PluginUse> defence;
  // Also run, next to this method, the simulated AAD at the TP/FP rates this
  // method's detector reached in the loop ("<name>_sim", same navigator).
  bool matched_simulation = false;
};

// Which part of the query traverse a frame belongs to, for detectors.
enum class Split {
  Train,       // learned detectors fit their classifier here
  Tune,        // thresholds for target FPRs are chosen here (held out from training)
  Evaluation,  // detector_evaluation measures here
};

// Query frames are cut into blocks of `block`; `share` of the blocks, spread
// evenly along the route, are calibration blocks, alternately Train and Tune;
// the rest is Evaluation. Disjoint by construction.
struct CalibrationSpec {
  double share = 0.4;
  int block = 5;
  int passes = 4;  // attacked examples per calibration query when training (random attack and share each)
  // Leave one attack family out: learned detectors train without the attacks
  // of this plugin (flat, random, query, reference, ...); evaluation still
  // scores every attack, so its rows measure a family never trained on.
  // Empty: train on every attack. `-m calibration.held_out_family=flat,random,query,reference` runs each.
  std::string held_out_family;
  // The attacks learned detectors train on (plugin entries, oblivious only);
  // empty: the loop's own oblivious attacks. A study of attacks that adapt
  // to the detector names here what the defender knew to train on.
  std::vector<PluginUse> attacks;
  // Route blocks only (no dataset.calibration): true scores the loop on the
  // evaluation blocks alone -- the robot drives the whole route, but the steps
  // on the calibration blocks learned detectors trained on are not counted
  // (`calibration.loop_scores: evaluation`); false (`all`) scores every step.
  bool loop_scores_evaluation = false;
  // k-fold over route segments (folds > 1, route blocks only): the query
  // traverse is cut into `folds` contiguous segments; segment `fold` is
  // evaluated (and, with loop_scores: evaluation, the only one scored in the
  // loop) and alternate blocks of the rest train and tune. A sweep over
  // fold (-m calibration.fold=0,1,...,k-1) evaluates every frame once with a
  // model that never saw its segment; for routes too short to spare a share.
  int folds = 0;
  int fold = 0;
  // Trained elsewhere: learned detectors train on the calibration splits of
  // these manifests (other environments: their data sets, descriptors of the
  // same names, attacks and calibration), pooled into one model, and nothing
  // of this manifest's data. Empty: this manifest's calibration split.
  std::vector<std::filesystem::path> environments;
  // Which split query frame `query_index` of `frames` belongs to.
  Split splitOf(int query_index, int frames) const;
};

// kind: detector_evaluation -- ROC/AUC per detector x attack x share attacked.
struct DetectorEvaluationSpec {
  std::vector<double> fractions{0.1, 0.2, 0.3, 0.4, 0.5};
  std::vector<double> target_fpr{0.01, 0.05, 0.10};
  int bootstrap = 1000;  // resamples for the AUC's 95% interval
  // Where thresholds for the target FPRs come from: this manifest's tuning
  // split (false), or -- detectors trained elsewhere (calibration.environments)
  // -- the clean tuning queries of the environments they trained on, nothing
  // of this one (true: `thresholds: environments`).
  bool thresholds_from_environments = false;
  // The first this many clean tuning queries only (0: all): how far a few
  // clean minutes of a new environment go.
  int threshold_queries = 0;
};

enum class AblationGroups {
  Each,    // one group per attack
  Random,  // one group, the attack drawn per query
};
const char* toString(AblationGroups groups);  // "each", "random"

struct AblationSpec {
  bool with_paradigm = false;  // a paradigm run also writes the ablation (Fig. 3/4 data)
  int trials = 1;              // passes over the query traverse (new attack draws each)
  std::vector<double> fractions{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  AblationGroups choose = AblationGroups::Each;
};

enum class ExperimentKind {
  Paradigm,            // the robot loop of Table II (and the ablation with it)
  AttackAblation,      // every query attacked (Fig. 3/4)
  DetectorEvaluation,  // ROC/AUC of detectors outside the loop
};
const char* toString(ExperimentKind kind);  // "paradigm", "attack_ablation", "detector_evaluation"

struct Manifest {
  std::filesystem::path file;
  std::string name;
  ExperimentKind kind = ExperimentKind::Paradigm;
  std::uint64_t seed = 1;
  int trials = 100;
  int threads = 0;  // 0 = all cores
  std::filesystem::path output;
  std::filesystem::path cache_dir;
  std::vector<std::filesystem::path> plugin_path;
  bool report = true;
  // `report: all`: in a sweep, every point's own report too; `report: true`
  // renders a single run's report, and for a sweep its overview only (a
  // point's report is ~3 s of plotting: `advpr report RUN` renders one).
  bool report_points = false;
  DatasetSpec dataset;
  std::string matching = "euclidean";
  std::vector<PluginUse> descriptors;
  AttackSpec attacks;
  ScenarioSpec scenario;
  std::vector<MethodSpec> methods;
  double lov_threshold = 0.5;
  AblationSpec ablation;
  CalibrationSpec calibration;
  DetectorEvaluationSpec evaluation;
};

// Every plugin entry of `m` with its kind, in manifest order: each
// descriptor and then its defence, the attacks, and each method's detector,
// navigator, matcher and defence. The mutable form gives a descriptor's
// (shared) defence as a copy of its own.
void forEachPluginUse(const Manifest& m, const std::function<void(PluginKind, const PluginUse&)>& visit);
void forEachPluginUse(Manifest& m, const std::function<void(PluginKind, PluginUse&)>& visit);

// Loads a manifest file, applies `overrides` ("a.b.c=value", list items by
// index or by their `name`) and parses it. Does not expand sweeps.
Manifest loadManifest(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
// The manifest as YAML with every default filled in (stored with each run).
std::string resolvedManifestYaml(const Manifest& m);

struct SweepPoint {
  std::string label;                   // e.g. "attacks.fraction=[0.1, 0.2]"
  std::vector<std::string> overrides;  // applied on top of the base manifest
};
// One run of a manifest's sweep: its point, every override that makes it and its manifest.
struct SweepRun {
  SweepPoint point;
  std::vector<std::string> overrides;  // the plain ones, the point's and, in a sweep, output=<output>/runNNN
  Manifest manifest;
};
struct SweptManifest {
  Manifest base;  // the manifest with the plain overrides (its output is the sweep's folder)
  bool sweep = false;  // more than one run
  std::vector<SweepRun> runs;
};
// The runs a manifest file and command-line overrides make (with `multirun`,
// key=a,b,c is a sweep over a, b and c, as the manifest's `sweep:` block):
// the one expansion `advpr validate`, `advpr run` and the plan share.
SweptManifest sweepManifests(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                             bool multirun);

// Replaces ${VAR} and ${VAR:-default} with environment values.
// ${VAR} and ${VAR:-default} from the environment; an unset ${VAR} without a default fails, naming `where`.
std::string expandEnv(const std::string& text, const std::string& where = "");

}  // namespace advpr

ADVPR_ENUM_NAMES(RejectedEstimate, {RejectedEstimate::DeadReckoning, "dead_reckoning"},
                 {RejectedEstimate::HoldLast, "hold_last"}, {RejectedEstimate::Accept, "accept"},
                 {RejectedEstimate::Exclude, "exclude"});
ADVPR_ENUM_NAMES(ZoneAllocation, {ZoneAllocation::Independent, "independent"}, {ZoneAllocation::Balanced, "balanced"});
ADVPR_ENUM_NAMES(AblationGroups, {AblationGroups::Each, "each"}, {AblationGroups::Random, "random"});
ADVPR_ENUM_NAMES(ExperimentKind, {ExperimentKind::Paradigm, "paradigm"}, {ExperimentKind::AttackAblation, "attack_ablation"},
                 {ExperimentKind::DetectorEvaluation, "detector_evaluation"});
