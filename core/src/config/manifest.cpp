// The manifest's schema: every top-level key, how it is read and how it is
// written into the resolved manifest; the checks across keys.
#include <advpr/match.hpp>

#include "config/manifest.hpp"
#include "config/manifest_sections.hpp"
#include "config/manifest_yaml.hpp"
#include "config/yaml_reader.hpp"

#include <cmath>
#include <functional>
#include <type_traits>
#include <variant>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// Every top-level manifest key, once: how it is read and how it is written
// into the resolved manifest (manifest_hash). A key exists only through its
// entry here, so parsing and resolving cannot drift apart (they did:
// plugin_path and report were read but never written). Entries run in order:
// a default may use earlier keys. Nested sections are tables of their own
// (config/manifest_sections.hpp).
using ManifestField = Field<Manifest>;

// Where results and the feature cache go: ${VAR} expanded; defaults from the name and $HOME.
std::vector<ManifestField> folderFields() {
  using E = YAML::Emitter;
  return {{"output", [](YamlReader& r, const std::string& k, Manifest& m) { m.output = expandEnv(r.getString(k, "results/" + m.name), r.where(k)); },
           [](E& out, const Manifest& m) { out << m.output.string(); }},
          {"cache_dir",
           [](YamlReader& r, const std::string& k, Manifest& m) {
             const char* home = std::getenv("HOME");
             m.cache_dir = expandEnv(r.getString(k, std::string(home ? home : ".") + "/.cache/advpr"), r.where(k));
           },
           [](E& out, const Manifest& m) { out << m.cache_dir.string(); }},
          {"plugin_path",
           [](YamlReader& r, const std::string& k, Manifest& m) {
             for (const auto& p : r.getStringList(k)) m.plugin_path.push_back(resolvePath(p, r.dirOf(k), r.where(k)));
           },
           [](E& out, const Manifest& m) {
             out << YAML::Flow << YAML::BeginSeq;
             for (const auto& p : m.plugin_path) out << p.string();
             out << YAML::EndSeq;
           }}};
}

// report: true | false | all (every sweep point's own report too).
ManifestField reportField() {
  return {"report",
          [](YamlReader& r, const std::string& k, Manifest& m) {
            const YAML::Node node = r.raw(k);
            m.report_points = node && node.IsScalar() && node.Scalar() == "all";
            m.report = m.report_points || r.getBool(k, true);
          },
          [](YAML::Emitter& out, const Manifest& m) {
            if (m.report_points) out << "all";
            else out << m.report;
          }};
}

const Section<Manifest>& manifestSection() {
  using E = YAML::Emitter;
  using M = Manifest;
  static const Section<M> metrics{{field::real("lov_threshold", &M::lov_threshold, 0.0, 1.0)}};
  static const Section<M> table = [] {
    Section<M> t;
    t.fields = {{"name", [](YamlReader& r, const std::string& k, M& m) { m.name = plainName(r, k, r.getString(k, m.file.stem().string())); },
                 [](E& out, const M& m) { out << m.name; }},
                field::named("kind", &M::kind), field::integer("seed", &M::seed, 0, INT64_MAX),
                field::integer("trials", &M::trials, 1, 1000000), field::integer("threads", &M::threads, 0, 1024)};
    for (auto& f : folderFields()) t.fields.push_back(std::move(f));
    t.fields.push_back(reportField());
    for (auto& f : std::vector<ManifestField>{
             field::section("dataset", &M::dataset, datasetSection()),
             field::oneOf("matching", &M::matching, enumNames<MatchMetric>()),
             {"descriptors", [](YamlReader& r, const std::string& k, M& m) { m.descriptors = parsePluginList(r, k, EntryKeys::WithDefence); },
              [](E& out, const M& m) { emitPluginList(out, m.descriptors); }},
             field::section("attacks", &M::attacks, attacksSection()),
             field::section("scenario", &M::scenario, scenarioSection()),
             {"methods", [](YamlReader& r, const std::string& k, M& m) { parseMethods(r, k.c_str(), m.methods); },
              [](E& out, const M& m) { emitMethods(out, m.methods); }},
             field::group("metrics", metrics), field::section("ablation", &M::ablation, ablationSection()),
             field::section("calibration", &M::calibration, calibrationSection()),
             field::section("evaluation", &M::evaluation, evaluationSection()),
             // Expanded into runs before parsing; each run's resolved manifest is one point.
             {"sweep", [](YamlReader& r, const std::string& k, M&) { r.raw(k); }, {}}})
      t.fields.push_back(std::move(f));
    return t;
  }();
  return table;
}

}  // namespace

Manifest parseManifest(const YAML::Node& root, const fs::path& file) {
  Manifest m;
  m.file = file;
  YamlReader r(root, "", file);
  parseInto(r, manifestSection(), m);
  m.dataset.unpack_dir = m.cache_dir;  // bag traverses unpack into the cache (data/bag_traverse.hpp)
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
  // Folds cut the query traverse into route blocks; a held-out traverse replaces that split (they were ignored).
  if (m.calibration.folds > 1 && m.dataset.hasCalibration())
    fail("{}: calibration.folds {} cuts the query traverse into folds, but dataset.calibration gives a held-out "
         "traverse to train on and the whole query traverse is evaluated; drop folds (or the calibration traverse)",
         file.string(), m.calibration.folds);
  if (m.scenario.odometry.recorded && (m.dataset.query.bag.empty() || m.dataset.query.odometry_topic.empty()))
    fail("{}: scenario.odometry.source is recorded, but the query traverse recorded no odometry; give dataset.query "
         "a bag with an odometry_topic, or use source: simulated", file.string());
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
  emitSection(out, manifestSection(), m);
  return std::string(out.c_str()) + "\n";
}

namespace {
template <typename M, typename Use, typename Visit>
void visitUses(M& m, Visit&& visit) {
  for (auto& d : m.descriptors) {
    visit(PluginKind::Descriptor, d);
    if (!d.defence) continue;
    if constexpr (std::is_const_v<M>) {
      visit(PluginKind::Defence, *d.defence);
    } else {
      auto copy = std::make_shared<PluginUse>(*d.defence);
      visit(PluginKind::Defence, *copy);
      d.defence = std::move(copy);
    }
  }
  for (auto& a : m.attacks.list) visit(PluginKind::Attack, a);
  for (auto& a : m.calibration.attacks) visit(PluginKind::Attack, a);
  for (auto& method : m.methods) {
    if (method.detector) visit(PluginKind::Detector, *method.detector);
    visit(PluginKind::Navigator, method.navigator);
    if (method.matcher) visit(PluginKind::Matcher, *method.matcher);
    if (method.defence) visit(PluginKind::Defence, *method.defence);
  }
}
}  // namespace

void forEachPluginUse(const Manifest& m, const std::function<void(PluginKind, const PluginUse&)>& visit) {
  visitUses<const Manifest, const PluginUse>(m, visit);
}
void forEachPluginUse(Manifest& m, const std::function<void(PluginKind, PluginUse&)>& visit) {
  visitUses<Manifest, PluginUse>(m, visit);
}

std::string resolutionKey(const PluginUse& use) {
  std::string key = use.plugin + "\n" + use.base_dir.string() + "\n";
  for (const auto& [name, value] : use.params) {
    key += name + "=" + std::to_string(value.index()) + ":";
    std::visit([&](const auto& v) {
      if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>) key += v;
      else if constexpr (std::is_same_v<std::decay_t<decltype(v)>, double>) key += fmt::format("{:.17g}", v);
      else key += std::to_string(v);
    }, value);
    if (const auto dir = use.param_dirs.find(name); dir != use.param_dirs.end()) key += "@" + dir->second.string();
    key += "\n";
  }
  return key;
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
