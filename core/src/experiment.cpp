#include "detector_evaluation.hpp"
#include "yaml_reader.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/experiment.hpp>
#include <advpr/feature_io.hpp>
#include <advpr/hash.hpp>
#include <advpr/interrupt.hpp>
#include <advpr/metrics.hpp>
#include <advpr/paradigm.hpp>
#include <advpr/results.hpp>

#include <unistd.h>

#include <chrono>
#include <optional>
#include <ctime>
#include <iostream>
#include <thread>

#ifndef ADVPR_GIT_HASH
#define ADVPR_GIT_HASH "unknown"
#endif

namespace advpr {

namespace fs = std::filesystem;

Params resolvePluginParams(const Registry& registry, PluginKind kind, const PluginUse& use) {
  const LoadedPlugin* plugin = registry.find(kind, use.plugin);
  if (!plugin) {
    std::vector<std::string> known;
    for (const auto* p : registry.list(kind)) known.push_back(p->info.name);
    fail("{}: no {} plugin named '{}' is loaded{} (known: {}); check the name or add its folder to "
         "plugin_path / ADVPR_PLUGIN_PATH",
         use.where, toString(kind), use.plugin, didYouMean(use.plugin, known),
         known.empty() ? "none" : fmt::format("{}", fmt::join(known, ", ")));
  }
  auto given = use.params;
  for (const auto& spec : plugin->info.params) {
    auto it = given.find(spec.name);
    if (!spec.is_path || it == given.end() || it->second.index() != 3) continue;
    fs::path p = expandEnv(std::get<std::string>(it->second));
    const auto dir = use.param_dirs.count(spec.name) ? use.param_dirs.at(spec.name) : use.base_dir;
    if (!p.empty() && p.is_relative()) p = (dir / p).lexically_normal();
    it->second = p.string();
  }
  return Params::resolve(plugin->info.params, given, use.where);
}

namespace {

std::string timestamp() {
  std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buf;
}

std::string hostName() {
  char buf[256] = {0};
  ::gethostname(buf, sizeof buf - 1);
  return buf;
}

ParadigmInputs paradigmInputs(const Manifest& m, const RunInputs& inputs, const std::vector<MethodFactory>& methods) {
  ParadigmInputs in;
  in.descriptors = &inputs.descriptors;
  in.images = inputs.imageData();
  in.reference_position = inputs.data.reference_position;
  in.query_position = inputs.data.query_position;
  in.tolerance = inputs.data.tolerance;
  in.unit = inputs.data.unit;
  in.attacks = inputs.attacks;
  in.methods = methods;
  in.scenario = m.scenario;
  in.fraction_min = m.attacks.fraction_min;
  in.fraction_max = m.attacks.fraction_max;
  in.lov_threshold = m.lov_threshold;
  in.seed = m.seed;
  in.trials = m.trials;
  in.threads = m.threads;
  return in;
}

// Sum of a property over a cell's trials.
double total(const CellResult& cell, const std::string& key) {
  double sum = 0;
  for (const auto& t : cell.trials)
    for (const auto& [k, v] : t)
      if (k == key) sum += v;
  return sum;
}

// For each method with matched_simulation: the simulated AAD at the TP/FP
// rates its real detector reached in this loop (per descriptor), with the same
// navigator, run on the same trials (common random numbers) and placed next to it.
void addMatchedSimulations(const Registry& registry, const Manifest& m, const ParadigmInputs& in,
                           ParadigmResult& result, std::ostream* log) {
  ParadigmInputs sim = in;
  sim.methods.clear();
  std::vector<std::size_t> after;  // index of the real method each simulation follows
  for (std::size_t k = 0; k < m.methods.size(); ++k) {
    if (!m.methods[k].matched_simulation) continue;
    MethodFactory f;
    f.name = m.methods[k].name + "_sim";
    f.navigator = in.methods[k].navigator;
    for (std::size_t d = 0; d < result.descriptors.size(); ++d) {
      const auto& cell = result.cells[d][k];
      const double attacked = total(cell, "attacked_steps"), clean = total(cell, "clean_steps");
      const double tp = attacked > 0 ? total(cell, "flags_on_attacked") / attacked : 0.0;
      const double fp = clean > 0 ? total(cell, "flags_on_clean") / clean : 0.0;
      PluginUse use{"simulated_aad", "simulated_aad", {{"tp", tp}, {"fp", fp}}, m.methods[k].detector->where, {}};
      f.detectors.push_back(build<Detector>(registry, PluginKind::Detector, use));
      if (log)
        *log << fmt::format("  {} on {}: measured TP {:.1f}% / FP {:.1f}% -> {}\n", m.methods[k].name,
                            result.descriptors[d], 100 * tp, 100 * fp, f.name);
    }
    sim.methods.push_back(std::move(f));
    after.push_back(k);
  }
  if (sim.methods.empty()) return;
  const auto extra = runParadigm(sim);
  result.steps += extra.steps;
  // Insert from the back so earlier indices stay valid.
  for (std::size_t j = after.size(); j-- > 0;) {
    const std::size_t at = after[j] + 1;
    result.methods.insert(result.methods.begin() + static_cast<long>(at), extra.methods[j]);
    for (std::size_t d = 0; d < result.descriptors.size(); ++d)
      result.cells[d].insert(result.cells[d].begin() + static_cast<long>(at), extra.cells[d][j]);
  }
}

struct PreparedRun {
  Manifest manifest;
  std::string resolved_yaml;
  std::string manifest_hash;
  std::string inputs_hash;  // content of the data and of the plugin libraries and files it uses
  TraverseHashes traverses;  // content of the data alone (part of inputs_hash; keys the feature cache)
};

// What a finished run depends on besides its resolved manifest: the bytes of
// every data file, of every plugin library it loads and of every file a
// plugin parameter names (models). A change to any of them re-runs it.
std::string inputsHash(const Registry& registry, const Manifest& m, const TraverseHashes& traverses) {
  Hasher h;
  h.add("reference").add(traverses.reference).add("query").add(traverses.query);
  for (const fs::path& p : {m.dataset.reference.positions, m.dataset.query.positions}) {
    std::error_code ec;
    if (!p.empty() && fs::is_regular_file(p, ec)) h.add(readFile(p));
  }
  auto addUse = [&](PluginKind kind, const PluginUse& use) {
    const LoadedPlugin* plugin = registry.find(kind, use.plugin);
    if (!plugin) return;  // reported when the run builds it
    std::error_code ec;
    if (fs::is_regular_file(plugin->library, ec)) h.add(readFile(plugin->library));
    const Params params = resolvePluginParams(registry, kind, use);
    for (const auto& spec : plugin->info.params) {
      if (!spec.is_path) continue;
      const std::string& path = params.getString(spec.name);
      if (!path.empty() && fs::is_regular_file(path, ec)) h.add(readFile(path));
    }
  };
  for (const auto& d : m.descriptors) addUse(PluginKind::Descriptor, d);
  for (const auto& a : m.attacks.list) addUse(PluginKind::Attack, a);
  for (const auto& method : m.methods) {
    if (method.detector) addUse(PluginKind::Detector, *method.detector);
    addUse(PluginKind::Navigator, method.navigator);
  }
  return h.hex();
}

PreparedRun prepare(const fs::path& file, const std::vector<std::string>& overrides, Registry& registry) {
  PreparedRun p;
  YAML::Node root = loadManifestYaml(file, overrides);
  p.manifest = parseManifest(root, file);
  p.resolved_yaml = resolvedManifestYaml(p.manifest);
  p.manifest_hash = Hasher().add(p.resolved_yaml).hex();
  registry.loadDefault(p.manifest.plugin_path);
  p.traverses = hashTraverses(loadDataset(p.manifest.dataset));
  p.inputs_hash = inputsHash(registry, p.manifest, p.traverses);
  return p;
}

// The value of a "key": "..." string field of record.json ("" if absent).
std::string recordField(const std::string& record, const std::string& key) {
  const std::string tag = "\"" + key + "\": \"";
  const auto at = record.find(tag);
  if (at == std::string::npos) return "";
  const auto end = record.find('"', at + tag.size());
  return end == std::string::npos ? "" : record.substr(at + tag.size(), end - at - tag.size());
}

enum class Finished { No, Same, StaleInputs, OtherConfiguration };

Finished finishedRun(const fs::path& dir, const PreparedRun& run) {
  std::error_code ec;
  if (!fs::exists(dir / "record.json", ec)) return Finished::No;
  const std::string record = readFile(dir / "record.json");
  if (record.find("\"complete\": true") == std::string::npos) return Finished::No;
  if (recordField(record, "manifest_hash") != run.manifest_hash) return Finished::OtherConfiguration;
  return recordField(record, "inputs_hash") == run.inputs_hash ? Finished::Same : Finished::StaleInputs;
}

void runOne(const PreparedRun& prepared, const std::vector<std::string>& overrides, const std::string& sweep_label,
            Registry& registry, std::ostream* log) {
  const Manifest& m = prepared.manifest;
  const auto started = timestamp();
  const auto t0 = Clock::now();
  registry.loadDefault(m.plugin_path);
  if (log) *log << fmt::format("advpr run {}{}\n", m.name, sweep_label.empty() ? "" : " [" + sweep_label + "]");
  const RunInputs inputs = loadRunInputs(registry, m, log, &prepared.traverses);
  const Dataset& data = inputs.data;
  const auto& desc_records = inputs.records;
  ensureDirectory(m.output, "output folder");
  std::string table;
  long long steps = 0;
  const auto methods = buildMethods(registry, m, inputs, log);
  const auto sim_start = Clock::now();
  if (m.kind == "paradigm") {
    const ParadigmInputs in = paradigmInputs(m, inputs, methods);
    ProgressBar bar(log, "trials");
    auto result = runParadigm(in, [&](int done, int total) { bar(done, total); });
    addMatchedSimulations(registry, m, in, result, log);
    steps = result.steps;
    table = writeParadigmResults(m.output, result, data.unit, data.name, data.unitLabel());
  }
  if (m.kind == "detector_evaluation") table = runDetectorEvaluation(m, inputs, methods, steps, log);
  if (m.kind == "attack_ablation" || m.ablation.with_paradigm) {
    ProgressBar bar(log, "attack ablation");
    const auto result = runAblation(m, data, inputs.descriptors, inputs.attacks, inputs.imageData(),
                                    [&](int done, int total) { bar(done, total); });
    if (m.kind == "attack_ablation") steps = static_cast<long long>(result.samples.size());
    table += fmt::format("\n## Attack ablation (every query attacked; errors in {})\n\n", data.unitLabel()) +
             writeAblationResults(m.output, result, data.unit, data.tolerance);
  }
  const double sim_seconds = std::chrono::duration<double>(Clock::now() - sim_start).count();
  if (log) *log << "\n" << table << "\n";

  std::string descriptors_json;
  for (const auto& r : desc_records)
    descriptors_json += fmt::format(
        "{}    {{\"name\": {}, \"plugin\": {}, \"params\": {}, \"dim\": {}, \"seconds\": {}, \"cached\": {}, "
        "\"reference_features\": {}, \"query_features\": {}}}",
        descriptors_json.empty() ? "" : ",\n", jsonEscape(r.label), jsonEscape(r.plugin), jsonEscape(r.params), r.dim,
        jsonNumber(r.seconds), r.cached ? "true" : "false", jsonEscape(r.reference_features.string()),
        jsonEscape(r.query_features.string()));
  std::string overrides_json;
  for (const auto& o : overrides) overrides_json += (overrides_json.empty() ? "" : ", ") + jsonEscape(o);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::string record = fmt::format(
      "{{\n  \"advpr_version\": {},\n  \"git_hash\": {},\n  \"abi_version\": {},\n  \"host\": {},\n"
      "  \"started\": {},\n  \"finished\": {},\n  \"seconds\": {},\n  \"seed\": {},\n  \"trials\": {},\n"
      "  \"threads\": {},\n  \"hardware_threads\": {},\n  \"manifest_file\": {},\n  \"overrides\": [{}],\n"
      "  \"sweep_point\": {},\n  \"kind\": {},\n  \"dataset\": {{\"name\": {}, \"reference_frames\": {}, "
      "\"query_frames\": {}, \"unit\": {}, \"unit_note\": {}, \"tolerance\": {}}},\n  \"descriptors\": [\n{}\n  ],\n"
      "  \"steps\": {},\n  \"simulation_seconds\": {},\n  \"steps_per_second\": {},\n"
      "  \"manifest_hash\": \"{}\",\n  \"inputs_hash\": \"{}\",\n  \"resolved_manifest\": {},\n  \"complete\": true\n}}\n",
      jsonEscape(kVersion), jsonEscape(ADVPR_GIT_HASH), kAbiVersion, jsonEscape(hostName()), jsonEscape(started),
      jsonEscape(timestamp()), jsonNumber(seconds), m.seed, m.trials, m.threads, std::thread::hardware_concurrency(),
      jsonEscape(m.file.string()), overrides_json, jsonEscape(sweep_label), jsonEscape(m.kind), jsonEscape(data.name),
      data.reference.size(), data.query.size(), jsonEscape(data.unit), jsonEscape(data.unit_note), jsonNumber(data.tolerance), descriptors_json,
      steps, jsonNumber(sim_seconds), jsonNumber(sim_seconds > 0 ? steps / sim_seconds : 0), prepared.manifest_hash,
      prepared.inputs_hash,
      jsonEscape(prepared.resolved_yaml));
  writeFileAtomic(m.output / "manifest.resolved.yaml", prepared.resolved_yaml);
  // Written last: its presence marks the run as finished.
  writeFileAtomic(m.output / "record.json", record);
  if (log) *log << fmt::format("  results in {} ({:.1f} s)\n", m.output.string(), seconds);
}

}  // namespace

// Hydra-style multirun: with -m, `key=a,b,c` (commas outside brackets and
// quotes) is a sweep over a, b and c; the other overrides apply to every run.
struct Multirun {
  std::vector<std::string> plain;                         // overrides for every run
  std::vector<std::pair<std::string, YAML::Node>> swept;  // key -> list of values
};

Multirun splitMultirun(const std::vector<std::string>& overrides, bool multirun) {
  Multirun out;
  auto& plain = out.plain;
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    std::vector<std::string> values;
    if (multirun && eq != std::string::npos) {
      int depth = 0;
      char quote = 0;
      std::string current;
      for (char c : o.substr(eq + 1)) {
        if (quote) quote = c == quote ? 0 : quote;
        else if (c == '"' || c == '\'') quote = c;
        else if (c == '[' || c == '{') ++depth;
        else if (c == ']' || c == '}') --depth;
        if (c == ',' && depth == 0 && !quote) {
          values.push_back(current);
          current.clear();
        } else {
          current += c;
        }
      }
      values.push_back(current);
    }
    if (values.size() < 2) {
      plain.push_back(o);
      continue;
    }
    YAML::Node list(YAML::NodeType::Sequence);
    for (const auto& v : values) {
      try {
        list.push_back(YAML::Load(v));
      } catch (const YAML::Exception& e) {
        fail("multirun override '{}': value '{}' is not valid YAML ({})", o, v, e.msg);
      }
    }
    out.swept.emplace_back(o.substr(0, eq), list);
  }
  return out;
}

std::vector<fs::path> runManifestFile(const fs::path& file, Registry& registry, const RunOptions& options) {
  const Multirun multirun = splitMultirun(options.overrides, options.multirun);
  const auto& base_overrides = multirun.plain;
  YAML::Node root = loadManifestYaml(file, base_overrides);
  for (const auto& [key, values] : multirun.swept) root["sweep"][key] = values;
  const auto points = expandSweep(root, file);
  std::vector<fs::path> outputs;
  const Manifest base = parseManifest(root, file);
  const fs::path& base_output = base.output;
  for (std::size_t i = 0; i < points.size(); ++i) {
    auto overrides = base_overrides;
    overrides.insert(overrides.end(), points[i].overrides.begin(), points[i].overrides.end());
    if (points.size() > 1) overrides.push_back(fmt::format("output={}/run{:03d}", base_output.string(), i));
    PreparedRun prepared = prepare(file, overrides, registry);
    const fs::path out = prepared.manifest.output;
    const Finished finished = finishedRun(out, prepared);
    if (finished == Finished::OtherConfiguration && !options.force)
      fail("{} already holds the finished results of a different configuration (its record.json has another "
           "manifest_hash); choose another output=..., or pass --force to replace them",
           out.string());
    if (finished == Finished::StaleInputs && options.log)
      *options.log << fmt::format("re-running {}: its data or plugin files changed since it finished\n", out.string());
    if (!options.force && finished == Finished::Same) {
      if (options.log) *options.log << fmt::format("skipping finished run {} ({})\n", out.string(), points[i].label);
      std::error_code ec;
      if (prepared.manifest.report && options.log && !fs::exists(out / "report" / "report.html", ec))
        renderReport(out, *options.log);  // an interrupted report is rebuilt
    } else {
      if (options.log && points.size() > 1)
        *options.log << fmt::format("[sweep {}/{}] {}\n", i + 1, points.size(), points[i].label);
      runOne(prepared, overrides, points[i].label, registry, options.log);
      if (prepared.manifest.report && options.log) renderReport(out, *options.log);
      checkInterrupt();  // a signal during the report: this run's results are complete, stop before the next
    }
    outputs.push_back(out);
  }
  // A sweep also gets an overview page (metric vs swept value) in its base folder.
  if (points.size() > 1 && base.report && options.log) renderReport(base_output, *options.log);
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
    for (const auto& d : m.descriptors) build<Descriptor>(registry, PluginKind::Descriptor, d);
    buildAttacks(registry, m);
    checkMethods(registry, m);
    loadDataset(m.dataset);
  }
  return static_cast<int>(points.size());
}

}  // namespace advpr
