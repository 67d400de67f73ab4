#include "ablation.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/experiment.hpp>
#include <advpr/feature_io.hpp>
#include <advpr/hash.hpp>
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
using Clock = std::chrono::steady_clock;

Params resolvePluginParams(const Registry& registry, PluginKind kind, const PluginUse& use) {
  const LoadedPlugin* plugin = registry.find(kind, use.plugin);
  if (!plugin) {
    std::string known;
    for (const auto* p : registry.list(kind)) known += (known.empty() ? "" : ", ") + p->info.name;
    fail("{}: no {} plugin named '{}' is loaded (known: {}); check the name or add its folder to "
         "plugin_path / ADVPR_PLUGIN_PATH",
         use.where, toString(kind), use.plugin, known.empty() ? "none" : known);
  }
  auto given = use.params;
  for (const auto& spec : plugin->info.params) {
    auto it = given.find(spec.name);
    if (!spec.is_path || it == given.end() || it->second.index() != 3) continue;
    fs::path p = expandEnv(std::get<std::string>(it->second));
    if (!p.empty() && p.is_relative()) p = (use.base_dir / p).lexically_normal();
    it->second = p.string();
  }
  return Params::resolve(plugin->info.params, given, use.where);
}

namespace {

template <typename Interface>
std::unique_ptr<Interface> build(const Registry& registry, PluginKind kind, const PluginUse& use,
                                 const Params& params) {
  try {
    return registry.create<Interface>(kind, use.plugin, params);
  } catch (const Error& e) {
    fail("{}: {}", use.where, e.what());
  }
}

template <typename Interface>
std::unique_ptr<Interface> build(const Registry& registry, PluginKind kind, const PluginUse& use) {
  return build<Interface>(registry, kind, use, resolvePluginParams(registry, kind, use));
}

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

// Hash of everything a traverse's features depend on: the bytes of its files.
std::string traverseHash(const Traverse& t) {
  Hasher h;
  if (!t.features.empty()) h.add(readFile(t.features));
  for (const auto& p : t.images) h.add(p.filename().string()).add(readFile(p));
  return h.hex();
}

struct DescriptorRecord {
  std::string label, plugin, params;
  fs::path reference_features, query_features;  // the cached .npy files, reusable with the precomputed plugin
  int dim = 0;
  double seconds = 0;
  bool cached = false;
};

class ProgressBar {
 public:
  ProgressBar(std::ostream* log, std::string what)
      : log_(log), what_(std::move(what)), tty_(log == &std::cerr && ::isatty(2)) {}
  // On a terminal: one line redrawn in place; in a log file: every 10%.
  void operator()(std::size_t done, std::size_t total) {
    if (!log_) return;
    if (!tty_) {
      const std::size_t decile = total ? 10 * done / total : 10;
      if (decile == last_decile_ && done < total) return;
      last_decile_ = decile;
      *log_ << fmt::format("  {} {}/{}\n", what_, done, total) << std::flush;
      return;
    }
    const auto now = Clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(500)) return;
    last_ = now;
    *log_ << fmt::format("\r  {} {}/{} ({:.0f}%)", what_, done, total, 100.0 * done / std::max<std::size_t>(total, 1))
          << (done >= total ? "\n" : "") << std::flush;
  }

 private:
  std::ostream* log_;
  std::string what_;
  bool tty_;
  std::size_t last_decile_ = 99;
  Clock::time_point last_{};
};

DescriptorData describeDataset(const Registry& registry, const PluginUse& use, const Dataset& data,
                               const Manifest& m, MatchMetric metric, DescriptorRecord& record, std::ostream* log,
                               bool image_space) {
  const auto start = Clock::now();
  const Params params = resolvePluginParams(registry, PluginKind::Descriptor, use);
  auto descriptor = build<Descriptor>(registry, PluginKind::Descriptor, use, params);
  record = {use.label, use.plugin, params.canonical()};
  const std::string ref_hash = traverseHash(data.reference);
  // The key covers the content of files the descriptor reads (a model, centroids), not only their names.
  Hasher files;
  const LoadedPlugin* plugin = registry.find(PluginKind::Descriptor, use.plugin);
  for (const auto& spec : plugin->info.params) {
    if (!spec.is_path) continue;
    const std::string path = params.getString(spec.name);
    std::error_code ec;
    if (!path.empty() && fs::is_regular_file(path, ec)) files.add(readFile(path));
  }
  const std::string key_base = fmt::format("{}|{}|abi{}|{}", use.plugin, params.canonical(), kAbiVersion, files.hex());
  auto cachePath = [&](const Traverse& t, const std::string& content) {
    Hasher h;
    h.add(key_base).add(t.role).add(content);
    if (t.role == "query" && descriptor->fitsOnReference()) h.add(ref_hash);
    return m.cache_dir / fmt::format("{}-{}-{}.npy", use.plugin, t.role, h.hex());
  };
  const fs::path ref_cache = cachePath(data.reference, ref_hash);
  const fs::path query_cache = cachePath(data.query, traverseHash(data.query));
  record.reference_features = ref_cache;
  record.query_features = query_cache;

  DescriptorData out;
  out.label = use.label;
  std::error_code ec;
  if (fs::exists(ref_cache, ec) && fs::exists(query_cache, ec)) {
    out.reference = readNpy(ref_cache);
    out.query = readNpy(query_cache);
    record.cached = true;
  } else {
    descriptor->fit(data.reference);
    ProgressBar ref_bar(log, use.label + " reference");
    out.reference = descriptor->describe(data.reference, std::ref(ref_bar));
    ProgressBar query_bar(log, use.label + " query");
    out.query = descriptor->describe(data.query, std::ref(query_bar));
  }
  checkFinite(out.reference, fmt::format("descriptor '{}' on the reference traverse", use.label));
  checkFinite(out.query, fmt::format("descriptor '{}' on the query traverse", use.label));
  if (static_cast<std::size_t>(out.reference.rows()) != data.reference.size() ||
      static_cast<std::size_t>(out.query.rows()) != data.query.size())
    fail("descriptor '{}' returned {}/{} rows for {}/{} frames", use.label, out.reference.rows(),
         out.query.rows(), data.reference.size(), data.query.size());
  if (!record.cached) {
    writeNpy(ref_cache, out.reference);
    writeNpy(query_cache, out.query);
  }
  out.matcher = std::make_unique<Matcher>(out.reference, out.query, metric);
  if (auto* image = dynamic_cast<ImageDescriptor*>(descriptor.get()); image && image_space) {
    // Image-space attacks describe attacked images with the fitted descriptor
    // (a cached run skipped fit(), so fit now).
    if (record.cached) image->fit(data.reference);
    descriptor.release();
    out.image_descriptor.reset(image);
  }
  out.value_min = out.reference.minCoeff();
  out.value_max = out.reference.maxCoeff();
  record.dim = static_cast<int>(out.reference.cols());
  record.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

std::vector<AttackEntry> buildAttacks(const Registry& registry, const Manifest& m) {
  std::vector<AttackEntry> out;
  const AttackSpace wanted = m.attacks.space == "image" ? AttackSpace::Image : AttackSpace::Feature;
  for (const auto& use : m.attacks.list) {
    std::shared_ptr<const Attack> attack = build<Attack>(registry, PluginKind::Attack, use);
    if (!supports(attack->space(), wanted))
      fail("{}: attack '{}' does not work in {} space", use.where, use.plugin, m.attacks.space);
    out.push_back({use.label, attack});
  }
  return out;
}

std::vector<MethodFactory> buildMethods(const Registry& registry, const Manifest& m) {
  std::vector<MethodFactory> out;
  for (const auto& method : m.methods) {
    MethodFactory f;
    f.name = method.name;
    if (method.detector) {
      build<Detector>(registry, PluginKind::Detector, *method.detector);  // fail early on bad params
      f.detector = [&registry, use = *method.detector] { return build<Detector>(registry, PluginKind::Detector, use); };
    }
    build<Navigator>(registry, PluginKind::Navigator, method.navigator);
    f.navigator = [&registry, use = method.navigator] { return build<Navigator>(registry, PluginKind::Navigator, use); };
    out.push_back(std::move(f));
  }
  return out;
}

struct PreparedRun {
  Manifest manifest;
  std::string resolved_yaml;
  std::string manifest_hash;
};

PreparedRun prepare(const fs::path& file, const std::vector<std::string>& overrides) {
  PreparedRun p;
  YAML::Node root = loadManifestYaml(file, overrides);
  p.manifest = parseManifest(root, file);
  p.resolved_yaml = resolvedManifestYaml(p.manifest);
  p.manifest_hash = Hasher().add(p.resolved_yaml).hex();
  return p;
}

bool alreadyComplete(const fs::path& dir, const std::string& manifest_hash) {
  std::error_code ec;
  if (!fs::exists(dir / "record.json", ec)) return false;
  const std::string record = readFile(dir / "record.json");
  return record.find("\"complete\": true") != std::string::npos &&
         record.find("\"manifest_hash\": \"" + manifest_hash + "\"") != std::string::npos;
}

void runOne(const PreparedRun& prepared, const std::vector<std::string>& overrides, const std::string& sweep_label,
            Registry& registry, std::ostream* log) {
  const Manifest& m = prepared.manifest;
  const auto started = timestamp();
  const auto t0 = Clock::now();
  registry.loadDefault(m.plugin_path);
  if (log) *log << fmt::format("advpr run {}{}\n", m.name, sweep_label.empty() ? "" : " [" + sweep_label + "]");
  const Dataset data = loadDataset(m.dataset);
  if (log)
    *log << fmt::format("  dataset {}: {} reference / {} query frames, distances in {}\n", data.name,
                        data.reference.size(), data.query.size(), data.unit);
  const MatchMetric metric = parseMatchMetric(m.matching);
  std::vector<DescriptorData> descs;
  std::vector<DescriptorRecord> desc_records;
  for (const auto& use : m.descriptors) {
    DescriptorRecord record;
    descs.push_back(describeDataset(registry, use, data, m, metric, record, log, m.attacks.space == "image"));
    desc_records.push_back(record);
    if (log) {
      // Clean single-image VPR, with the same metric functions as the results.
      std::vector<double> estimated;
      for (std::size_t i = 0; i < data.query.size(); ++i)
        estimated.push_back(data.reference_position[descs.back().matcher->clean(static_cast<int>(i)).index]);
      const double recall = metrics::recallAt(metrics::alongTrackErrors(estimated, data.query_position), data.tolerance);
      *log << fmt::format("  descriptor {}: {} dimensions{}, clean Recall@1 {:.1f}% (within {} {})\n", use.label,
                          record.dim, record.cached ? " (cached)" : "", 100.0 * recall, data.tolerance, data.unit);
    }
  }
  const auto attacks = buildAttacks(registry, m);
  std::optional<ImageData> images;
  if (m.attacks.space == "image") images = loadImages(data, descs, m);
  const ImageData* image_data = images ? &*images : nullptr;
  fs::create_directories(m.output);
  std::string table;
  long long steps = 0;
  const auto sim_start = Clock::now();
  if (m.kind == "paradigm") {
    ParadigmInputs in;
    in.descriptors = &descs;
    in.images = image_data;
    in.reference_position = data.reference_position;
    in.query_position = data.query_position;
    in.tolerance = data.tolerance;
    in.attacks = attacks;
    in.methods = buildMethods(registry, m);
    in.scenario = m.scenario;
    in.fraction_min = m.attacks.fraction_min;
    in.fraction_max = m.attacks.fraction_max;
    in.lov_threshold = m.lov_threshold;
    in.seed = m.seed;
    in.trials = m.trials;
    in.threads = m.threads;
    ProgressBar bar(log, "trials");
    const auto result = runParadigm(in, [&](int done, int total) { bar(done, total); });
    steps = result.steps;
    table = writeParadigmResults(m.output, result, data.unit, data.name);
  }
  if (m.kind == "attack_ablation" || m.ablation.with_paradigm) {
    const auto result = runAblation(m, data, descs, attacks, image_data);
    if (m.kind == "attack_ablation") steps = static_cast<long long>(result.samples.size());
    table += "\n## Attack ablation (every query attacked)\n\n" +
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
      "\"query_frames\": {}, \"unit\": {}, \"tolerance\": {}}},\n  \"descriptors\": [\n{}\n  ],\n"
      "  \"steps\": {},\n  \"simulation_seconds\": {},\n  \"steps_per_second\": {},\n"
      "  \"manifest_hash\": \"{}\",\n  \"resolved_manifest\": {},\n  \"complete\": true\n}}\n",
      jsonEscape(kVersion), jsonEscape(ADVPR_GIT_HASH), kAbiVersion, jsonEscape(hostName()), jsonEscape(started),
      jsonEscape(timestamp()), jsonNumber(seconds), m.seed, m.trials, m.threads, std::thread::hardware_concurrency(),
      jsonEscape(m.file.string()), overrides_json, jsonEscape(sweep_label), jsonEscape(m.kind), jsonEscape(data.name),
      data.reference.size(), data.query.size(), jsonEscape(data.unit), jsonNumber(data.tolerance), descriptors_json,
      steps, jsonNumber(sim_seconds), jsonNumber(sim_seconds > 0 ? steps / sim_seconds : 0), prepared.manifest_hash,
      jsonEscape(prepared.resolved_yaml));
  writeFileAtomic(m.output / "manifest.resolved.yaml", prepared.resolved_yaml);
  // Written last: its presence marks the run as finished.
  writeFileAtomic(m.output / "record.json", record);
  if (log) *log << fmt::format("  results in {} ({:.1f} s)\n", m.output.string(), seconds);
}

}  // namespace

std::vector<fs::path> runManifestFile(const fs::path& file, Registry& registry, const RunOptions& options) {
  YAML::Node root = loadManifestYaml(file, options.overrides);
  const auto points = expandSweep(root, file);
  std::vector<fs::path> outputs;
  const Manifest base = parseManifest(root, file);
  const fs::path& base_output = base.output;
  for (std::size_t i = 0; i < points.size(); ++i) {
    auto overrides = options.overrides;
    overrides.insert(overrides.end(), points[i].overrides.begin(), points[i].overrides.end());
    if (points.size() > 1) overrides.push_back(fmt::format("output={}/run{:03d}", base_output.string(), i));
    PreparedRun prepared = prepare(file, overrides);
    const fs::path out = prepared.manifest.output;
    if (!options.force && alreadyComplete(out, prepared.manifest_hash)) {
      if (options.log) *options.log << fmt::format("skipping finished run {} ({})\n", out.string(), points[i].label);
    } else {
      if (options.log && points.size() > 1)
        *options.log << fmt::format("[sweep {}/{}] {}\n", i + 1, points.size(), points[i].label);
      runOne(prepared, overrides, points[i].label, registry, options.log);
      if (prepared.manifest.report && options.log) renderReport(out, *options.log);
    }
    outputs.push_back(out);
  }
  // A sweep also gets an overview page (metric vs swept value) in its base folder.
  if (points.size() > 1 && base.report && options.log) renderReport(base_output, *options.log);
  return outputs;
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
    buildMethods(registry, m);
    loadDataset(m.dataset);
  }
  return static_cast<int>(points.size());
}

}  // namespace advpr
