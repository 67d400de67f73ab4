#include "run/plan.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/hash.hpp>

#include "base/json_depth.hpp"
#include "loop/detector_stage.hpp"
#include "plugin/plugin_use.hpp"
#include "run/study.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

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

// What each detector-aware attack's attacker knows, stated under Table II with the protocol ("" when all are oblivious).
std::string threatModels(const std::vector<PluginUse>& attacks, bool first) {
  std::vector<std::string> known;
  for (const auto& a : attacks)
    if (a.threat_model != ThreatModel::Oblivious)
      known.push_back(fmt::format("{} {}{}", a.label, toString(a.threat_model),
                                  a.query_budget ? fmt::format(" ({} probes per attacked step)", a.query_budget) : ""));
  if (known.empty()) return "";
  return fmt::format("{}attackers that know the detector: {}{}", first ? "" : "; ", fmt::join(known, ", "),
                     known.size() < attacks.size() ? "; the others oblivious" : "");
}

// 3: each run holds its studies' part shapes (Study::shape) and the part identity (result_hash).
// 4: written member by member (ADVPR_JSON_FIELDS): a run's identity is "id".
// 5: units shared across a sweep's points (WorkUnit::shared, shared_owner).
constexpr const char* kPlanFormat = "advpr-plan/5";

// A plugin script's helper modules: the `_*.py` files beside it, which its
// folder's plugins import (docs/python.md), in name order; none for a library.
std::vector<fs::path> scriptHelpers(const fs::path& library) {
  std::vector<fs::path> helpers;
  std::error_code ec;
  if (library.extension() != ".py") return helpers;
  for (const auto& entry : fs::directory_iterator(library.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 3 && name[0] == '_' && entry.path().extension() == ".py" && entry.is_regular_file(ec))
      helpers.push_back(entry.path());
  }
  std::sort(helpers.begin(), helpers.end());
  return helpers;
}

// What a finished run depends on besides its resolved manifest: the bytes of
// every data file, of every plugin library or script it loads (a script's
// helper modules too) and of every file a plugin parameter names (models). A
// change to any of them re-runs it.
std::string inputsHash(const Registry& registry, const Manifest& m, const TraverseHashes& traverses) {
  Hasher h;
  // Each file's digest once: eight attacks share four libraries, seven methods a navigator's.
  std::map<std::string, std::string> digests;
  auto digest = [&](const fs::path& p) -> const std::string& {
    auto [it, fresh] = digests.try_emplace(p.string());
    if (fresh) it->second = Hasher().add(readFile(p)).hex();
    return it->second;
  };
  h.add("reference").add(traverses.reference).add("query").add(traverses.query);
  if (m.dataset.hasCalibration()) {  // the held-out traverse detectors train on
    h.add("calibration").add(hashTraverses(loadCalibrationDataset(m.dataset), m.cache_dir).query);
  }
  // The position files the run reads: a bag traverse's are those it unpacked to (its frames are in the
  // traverse hashes), with the query's recorded odometry -- not the whole bag read again at every start.
  const DatasetSpec read = withBagsUnpacked(m.dataset);
  for (const fs::path& p : {read.reference.positions, read.query.positions, read.query.odometry}) {
    std::error_code ec;
    if (!p.empty() && fs::is_regular_file(p, ec)) h.add(readFile(p));
  }
  auto addUse = [&](PluginKind kind, const PluginUse& use) {
    const LoadedPlugin* plugin = registry.find(kind, use.plugin);
    if (!plugin) return;  // reported when the run builds it
    std::error_code ec;
    if (fs::is_regular_file(plugin->library, ec)) h.add(digest(plugin->library));
    for (const fs::path& helper : scriptHelpers(plugin->library)) h.add(helper.filename().string()).add(digest(helper));
    const Params params = resolvePluginParams(registry, kind, use);
    for (const auto& spec : plugin->info.params) {
      if (!spec.is_path) continue;
      const std::string& path = params.getString(spec.name);
      if (!path.empty() && fs::is_regular_file(path, ec)) h.add(digest(path));
    }
  };
  forEachPluginUse(m, addUse);
  return h.hex();
}

// The manifest as its numbers see it: where it reads and writes (output,
// cache, plugin folders, the data's and every path parameter's location --
// their bytes are in inputs_hash) and how many threads compute it (no number
// depends on it) left out. Parts and finished runs are keyed by its hash, so
// shards on nodes with other mount points, caches, working directories or
// thread counts merge, and a resumed run reuses every finished part.
std::string resultHash(const Registry& registry, const Manifest& m) {
  Manifest r = m;
  r.output.clear();
  r.cache_dir.clear();
  r.plugin_path.clear();
  r.threads = 0;
  r.report = false;
  r.report_points = false;
  for (TraverseSpec* t : {&r.dataset.reference, &r.dataset.query, &r.dataset.calibration}) {
    t->images.clear();
    t->features.clear();
    t->positions.clear();
    t->bag.clear();  // its topics then go unwritten: what they give (frames, positions) is in inputs_hash
  }
  forEachPluginUse(r, [&](PluginKind kind, PluginUse& use) {
    if (const LoadedPlugin* plugin = registry.find(kind, use.plugin))
      for (const auto& spec : plugin->info.params)
        if (spec.is_path && use.params.count(spec.name)) use.params[spec.name] = std::string();
  });
  return Hasher().add("result").add(resolvedManifestYaml(r)).hex();
}

std::vector<WorkUnit> unitsOf(const Manifest& m, std::size_t queries) {
  std::vector<WorkUnit> units;
  for (const Study* study : studies())
    if (study->runsIn(m)) study->planUnits(m, queries, units);
  // Each descriptor's units side by side (paradigm blocks, then ablation
  // blocks), all-descriptor units last: a process loads a descriptor's
  // features once, and a shard's stretch of the plan touches few descriptors.
  // The merge appends each study's parts in this order, which keeps trials
  // and descriptors ascending within each study.
  auto key = [](const WorkUnit& u) { return u.descriptor < 0 ? std::numeric_limits<int>::max() : u.descriptor; };
  std::stable_sort(units.begin(), units.end(), [&](const WorkUnit& a, const WorkUnit& b) { return key(a) < key(b); });
  return units;
}

// Marks the units that sweep points share: for each study with
// sharedInputs(), the points whose reduced manifests (and the bytes those
// read) agree compute its units once, in the first such point.
void shareAcrossSweep(Registry& registry, PlannedManifest& out) {
  for (const Study* study : studies()) {
    std::map<std::string, std::size_t> first;  // key -> the first run that has it
    for (std::size_t r = 0; r < out.plan.runs.size(); ++r) {
      const std::optional<Manifest> reads = study->sharedInputs(out.prepared[r].manifest);
      if (!reads) continue;
      const std::string key = Hasher()
                                  .add(study->name())
                                  .add(resultHash(registry, *reads))
                                  .add(inputsHash(registry, *reads, out.prepared[r].listed.hashes))
                                  .hex();
      const auto [it, fresh] = first.try_emplace(key, r);
      for (WorkUnit& unit : out.plan.runs[r].units) {
        if (unit.study != study->name()) continue;
        unit.shared = Hasher().add(key).add(unit.id).hex();
        if (!fresh) {
          unit.shared_owner = static_cast<int>(it->second);
          unit.cost = 0;  // its owner's work
        }
      }
    }
    // A key no other point has is the run's own after all.
    std::map<std::string, int> uses;
    for (const auto& run : out.plan.runs)
      for (const auto& unit : run.units)
        if (!unit.shared.empty()) ++uses[unit.shared];
    for (auto& run : out.plan.runs)
      for (auto& unit : run.units)
        if (!unit.shared.empty() && uses[unit.shared] < 2) unit.shared.clear();
  }
}

}  // namespace

PlannedManifest planManifest(const fs::path& file, Registry& registry, const std::vector<std::string>& overrides,
                             bool multirun) {
  SweptManifest swept = sweepManifests(file, overrides, multirun);
  PlannedManifest out;
  Plan& plan = out.plan;
  plan.base_output = swept.base.output;
  plan.sweep = swept.sweep;
  plan.report = swept.base.report;
  for (auto& point : swept.runs) {
    PreparedRun prepared;
    prepared.manifest = std::move(point.manifest);
    registry.loadDefault(prepared.manifest.plugin_path);
    resolvePluginUses(registry, prepared.manifest);  // once: every later stage reads use.resolved
    const Manifest& m = prepared.manifest;
    for (int d = -1; d < static_cast<int>(m.descriptors.size()); ++d) {
      Manifest sub = manifestOfDescriptor(m, d);
      prepared.groups.push_back({sub, describeInputsOf(sub), detectorStageInputsOf(sub)});
    }
    prepared.listed.data = std::make_shared<const Dataset>(loadDataset(m.dataset));
    const Dataset& data = *prepared.listed.data;
    prepared.listed.hashes = hashTraverses(data, m.cache_dir);
    RunPlan run;
    run.output = m.output;
    run.id.sweep_point = point.point.label;
    run.id.overrides = point.overrides;
    run.id.manifest_file = m.file.string();
    run.id.kind = toString(m.kind);
    run.id.resolved_manifest = resolvedManifestYaml(m);
    run.id.manifest_hash = Hasher().add(run.id.resolved_manifest).hex();
    run.id.result_hash = resultHash(registry, m);
    run.id.inputs_hash = inputsHash(registry, m, prepared.listed.hashes);
    run.id.seed = m.seed;
    run.id.trials = m.trials;
    run.id.threads = m.threads;
    run.report = m.report && (!plan.sweep || m.report_points);  // a sweep's overview is rendered once, at its end
    run.id.dataset = {data.name, data.reference.size(), data.query.size(), data.unit, data.unit_note, data.unitLabel(),
                   data.tolerance};
    for (const auto& d : m.descriptors) run.descriptors.push_back(d.label);
    run.units = unitsOf(m, data.query.size());
    for (const Study* study : studies())
      if (study->runsIn(m)) run.shapes[study->name()] = study->shape(m, data.query.size());
    // Stated where a real (not simulated) detector is run: simulated ones train on nothing.
    if (std::any_of(m.methods.begin(), m.methods.end(), [&](const MethodSpec& s) {
          return s.detector && !build<Detector>(registry, *s.detector)->usesGroundTruth();
        }))
      run.protocol = protocolDescription(prepared.group(-1).detector_stage);
    run.protocol += threatModels(m.attacks.list, run.protocol.empty());
    plan.runs.push_back(std::move(run));
    out.prepared.push_back(std::move(prepared));
  }
  if (plan.sweep) shareAcrossSweep(registry, out);
  return out;
}

std::string planJson(const Plan& plan) {
  Json j{{"format", kPlanFormat}};
  const Json body = plan;  // named: items() of a temporary would outlive it
  for (const auto& [key, value] : body.items()) j[key] = value;
  return j.dump(1) + "\n";
}

Plan readPlan(const fs::path& plan_file) {
  std::error_code ec;
  if (!fs::exists(plan_file, ec))
    fail("{} does not exist: pass the output folder of a run started with --shard or under mpirun (it writes "
         "plan.json there)", plan_file.string());
  try {
    const std::string text = readFile(plan_file);
    checkJsonDepth(text, plan_file);
    const Json j = Json::parse(text);
    if (j.at("format") != kPlanFormat)
      fail("{}: format '{}' is not {}; merge it with the advpr that wrote it", plan_file.string(),
           j.at("format").dump(), kPlanFormat);
    Plan plan = j.get<Plan>();
    for (const auto& run : plan.runs)
      for (const auto& u : run.units) studyNamed(u.study, plan_file.string());  // one this advpr knows
    return plan;
  } catch (const Json::exception& e) {
    fail("{} is not a readable plan ({}); re-run the shards to write it again", plan_file.string(), e.what());
  }
}

fs::path planFile(const fs::path& base_output) { return base_output / "plan.json"; }

std::vector<std::pair<std::size_t, std::size_t>> unitsOfShard(const Plan& plan, int index, int count) {
  double total = 0;
  for (const auto& r : plan.runs)
    for (const auto& u : r.units) total += u.cost;
  std::vector<std::pair<std::size_t, std::size_t>> mine;
  double before = 0;
  for (std::size_t r = 0; r < plan.runs.size(); ++r)
    for (std::size_t u = 0; u < plan.runs[r].units.size(); ++u) {
      const double cost = plan.runs[r].units[u].cost;
      // A unit belongs to the shard whose share of the total holds its midpoint.
      const double mid = total > 0 ? (before + cost / 2) / total : 0.0;
      const int owner = std::min(count - 1, static_cast<int>(std::floor(mid * count)));
      if (owner == index) mine.emplace_back(r, u);
      before += cost;
    }
  return mine;
}

fs::path partsDir(const RunPlan& run) { return run.output / "parts"; }
fs::path partFile(const RunPlan& run, const WorkUnit& unit) {
  if (unit.shared.empty()) return partsDir(run) / (unit.id + ".part");
  return run.output.parent_path() / "parts" / fmt::format("{}-{}.part", unit.id, unit.shared.substr(0, 16));
}

std::pair<std::string, std::string> partIdentity(const RunPlan& run, const WorkUnit& unit) {
  if (unit.shared.empty()) return {run.id.result_hash, run.id.inputs_hash};
  return {unit.shared, unit.shared};
}

bool ownerComputes(const Plan& plan, const WorkUnit& unit) {
  if (unit.shared_owner < 0 || static_cast<std::size_t>(unit.shared_owner) >= plan.runs.size()) return false;
  return finishedRun(plan.runs[static_cast<std::size_t>(unit.shared_owner)]) != Finished::Same;
}

void removeSharedParts(const Plan& plan) {
  if (!std::all_of(plan.runs.begin(), plan.runs.end(), [](const RunPlan& r) { return finishedRun(r) == Finished::Same; }))
    return;
  std::error_code ec;
  for (const auto& run : plan.runs)
    for (const auto& unit : run.units)
      if (!unit.shared.empty()) fs::remove(partFile(run, unit), ec);
  fs::remove(plan.base_output / "parts", ec);  // only when empty
}

Finished finishedRun(const RunPlan& run) {
  const auto record = finishedRecord(run.output);
  if (!record) return Finished::No;
  if (record->result_hash.empty()) return Finished::OlderVersion;
  if (record->result_hash != run.id.result_hash) return Finished::OtherConfiguration;
  if (record->inputs_hash != run.id.inputs_hash) return Finished::StaleInputs;
  return missingResultFile(run).empty() ? Finished::Same : Finished::ResultFileMissing;
}

std::string missingResultFile(const RunPlan& run) {
  std::error_code ec;
  for (const auto& [study, shape] : run.shapes.items())
    for (const auto& file : studyNamed(study).resultFiles())
      if (!fs::is_regular_file(run.output / file, ec)) return file;
  return "";
}

}  // namespace advpr
