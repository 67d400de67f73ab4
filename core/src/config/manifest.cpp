// The manifest's schema: every top-level key, how it is read and how it is
// written into the resolved manifest; the checks across keys.
#include "config/manifest_yaml.hpp"
#include "config/yaml_reader.hpp"
#include "config/manifest_sections.hpp"

#include <advpr/manifest.hpp>
#include <advpr/match.hpp>

#include <cmath>
#include <functional>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// manifest_hash). A key exists only through its entry here, so parsing and
// resolving cannot drift apart (they did: plugin_path and report were read
// but never written). Entries run in order: a default may use earlier keys.
struct ManifestKey {
  const char* key;
  std::function<void(YamlReader& r, const char* key, Manifest& m)> parse;
  // Writes the value; empty: the key is not part of a resolved run.
  std::function<void(YAML::Emitter& out, const Manifest& m)> emit;
};

const std::vector<ManifestKey>& manifestKeys() {
  using E = YAML::Emitter;
  static const std::vector<ManifestKey> keys = {
      {"name", [](YamlReader& r, const char* k, Manifest& m) { m.name = r.getString(k, m.file.stem().string()); },
       [](E& out, const Manifest& m) { out << m.name; }},
      {"kind", [](YamlReader& r, const char* k, Manifest& m) { m.kind = r.getEnum(k, m.kind); },
       [](E& out, const Manifest& m) { out << toString(m.kind); }},
      {"seed", [](YamlReader& r, const char* k, Manifest& m) { m.seed = static_cast<std::uint64_t>(r.getInt(k, 1, 0, INT64_MAX)); },
       [](E& out, const Manifest& m) { out << m.seed; }},
      {"trials", [](YamlReader& r, const char* k, Manifest& m) { m.trials = static_cast<int>(r.getInt(k, 100, 1, 1000000)); },
       [](E& out, const Manifest& m) { out << m.trials; }},
      {"threads", [](YamlReader& r, const char* k, Manifest& m) { m.threads = static_cast<int>(r.getInt(k, 0, 0, 1024)); },
       [](E& out, const Manifest& m) { out << m.threads; }},
      {"output", [](YamlReader& r, const char* k, Manifest& m) { m.output = expandEnv(r.getString(k, "results/" + m.name)); },
       [](E& out, const Manifest& m) { out << m.output.string(); }},
      {"cache_dir",
       [](YamlReader& r, const char* k, Manifest& m) {
         const char* home = std::getenv("HOME");
         m.cache_dir = expandEnv(r.getString(k, std::string(home ? home : ".") + "/.cache/advpr"));
       },
       [](E& out, const Manifest& m) { out << m.cache_dir.string(); }},
      {"plugin_path",
       [](YamlReader& r, const char* k, Manifest& m) {
         for (const auto& p : r.getStringList(k)) m.plugin_path.push_back(resolvePath(p, r.dirOf(k)));
       },
       [](E& out, const Manifest& m) {
         out << YAML::Flow << YAML::BeginSeq;
         for (const auto& p : m.plugin_path) out << p.string();
         out << YAML::EndSeq;
       }},
      {"report",
       [](YamlReader& r, const char* k, Manifest& m) {
         const YAML::Node node = r.raw(k);
         m.report_points = node && node.IsScalar() && node.Scalar() == "all";
         m.report = m.report_points || r.getBool(k, true);
       },
       [](E& out, const Manifest& m) {
         if (m.report_points) out << "all";
         else out << m.report;
       }},
      {"dataset", [](YamlReader& r, const char* k, Manifest& m) { m.dataset = parseDataset(r.child(k)); },
       [](E& out, const Manifest& m) { emitDataset(out, m.dataset); }},
      {"matching", [](YamlReader& r, const char* k, Manifest& m) { m.matching = r.getChoice(k, m.matching, enumNames<MatchMetric>()); },
       [](E& out, const Manifest& m) { out << m.matching; }},
      {"descriptors", [](YamlReader& r, const char* k, Manifest& m) { m.descriptors = parsePluginList(r, k, true); },
       [](E& out, const Manifest& m) { emitPluginList(out, m.descriptors); }},
      {"attacks", [](YamlReader& r, const char* k, Manifest& m) { parseAttacks(r.child(k), m.attacks); },
       [](E& out, const Manifest& m) { emitAttacks(out, m.attacks); }},
      {"scenario", [](YamlReader& r, const char* k, Manifest& m) { m.scenario = parseScenario(r.child(k)); },
       [](E& out, const Manifest& m) { emitScenario(out, m.scenario); }},
      {"methods", [](YamlReader& r, const char* k, Manifest& m) { parseMethods(r, k, m.methods); },
       [](E& out, const Manifest& m) { emitMethods(out, m.methods); }},
      {"metrics", [](YamlReader& r, const char* k, Manifest& m) { m.lov_threshold = parseMetrics(r.child(k), m.lov_threshold); },
       [](E& out, const Manifest& m) { emitMetrics(out, m.lov_threshold); }},
      {"ablation", [](YamlReader& r, const char* k, Manifest& m) { parseAblation(r.child(k), m.ablation); },
       [](E& out, const Manifest& m) { emitAblation(out, m.ablation); }},
      {"calibration", [](YamlReader& r, const char* k, Manifest& m) { m.calibration = parseCalibration(r.child(k)); },
       [](E& out, const Manifest& m) { emitCalibration(out, m.calibration); }},
      {"evaluation", [](YamlReader& r, const char* k, Manifest& m) { m.evaluation = parseEvaluation(r.child(k)); },
       [](E& out, const Manifest& m) { emitEvaluation(out, m.evaluation); }},
      // Expanded into runs before parsing; each run's resolved manifest is one point.
      {"sweep", [](YamlReader& r, const char* k, Manifest&) { r.raw(k); }, {}},
  };
  return keys;
}

}  // namespace

Manifest parseManifest(const YAML::Node& root, const fs::path& file) {
  Manifest m;
  m.file = file;
  YamlReader r(root, "", file);
  for (const auto& key : manifestKeys()) key.parse(r, key.key, m);
  r.finish();
  // Checks across keys.
  if (m.descriptors.empty()) fail("{}: 'descriptors' must list at least one descriptor", file.string());
  if (m.attacks.list.empty()) fail("{}: attacks.list must name at least one attack", file.string());
  if (!m.calibration.held_out_family.empty()) {
    std::vector<std::string> families;
    for (const auto& a : m.attacks.list)
      if (std::find(families.begin(), families.end(), a.plugin) == families.end()) families.push_back(a.plugin);
    if (std::find(families.begin(), families.end(), m.calibration.held_out_family) == families.end())
      fail("{}: calibration.held_out_family '{}' is not the plugin of any attack in attacks.list (families: {})",
           file.string(), m.calibration.held_out_family, fmt::join(families, ", "));
    if (families.size() < 2)
      fail("{}: calibration.held_out_family '{}' leaves no attack to train on; attacks.list has only that family",
           file.string(), m.calibration.held_out_family);
  }
  if (m.kind == ExperimentKind::Paradigm && m.methods.empty())
    fail("{}: a paradigm manifest needs at least one entry in 'methods'", file.string());
  if (m.kind == ExperimentKind::DetectorEvaluation) {
    bool any = false;
    for (const auto& method : m.methods) any = any || method.detector.has_value();
    if (!any) fail("{}: a detector_evaluation manifest needs at least one method with a detector", file.string());
  }
  return m;
}

Manifest loadManifest(const fs::path& file, const std::vector<std::string>& overrides) {
  return parseManifest(loadManifestYaml(file, overrides), file);
}


std::string resolvedManifestYaml(const Manifest& m) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const auto& key : manifestKeys()) {
    if (!key.emit) continue;
    out << YAML::Key << key.key << YAML::Value;
    key.emit(out, m);
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

const char* toString(RejectedEstimate mode) { return enumName(mode); }
const char* toString(ExperimentKind kind) { return enumName(kind); }
const char* toString(AblationGroups groups) { return enumName(groups); }
const char* toString(ZoneAllocation mode) { return enumName(mode); }

Split CalibrationSpec::splitOf(int query_index, int frames) const {
  if (folds > 1) {
    const long long begin = static_cast<long long>(fold) * frames / folds;
    const long long end = static_cast<long long>(fold + 1) * frames / folds;
    if (query_index >= begin && query_index < end) return Split::Evaluation;
    return (query_index / block) % 2 == 0 ? Split::Train : Split::Tune;
  }
  // Block b is a calibration block when floor((b + 1) * share) steps up:
  // `share` of the blocks, spread evenly; the k-th of them is Train for even k.
  const long long b = query_index / block;
  const double k = std::floor((b + 1) * share);
  if (k == std::floor(b * share)) return Split::Evaluation;
  return static_cast<long long>(k) % 2 == 1 ? Split::Train : Split::Tune;
}

}  // namespace advpr
