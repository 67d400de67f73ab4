#include "config/manifest_yaml.hpp"
#include "config/yaml_reader.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/manifest.hpp>
#include <advpr/match.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <regex>

namespace advpr {

namespace fs = std::filesystem;

std::string expandEnv(const std::string& text) {
  static const std::regex var(R"(\$\{([A-Za-z_][A-Za-z0-9_]*)(:-([^}]*))?\})");
  std::string out;
  auto begin = std::sregex_iterator(text.begin(), text.end(), var);
  std::size_t last = 0;
  for (auto it = begin; it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    out += text.substr(last, m.position() - last);
    const char* value = std::getenv(m[1].str().c_str());
    out += (value && *value) ? std::string(value) : m[3].str();
    last = m.position() + m.length();
  }
  return out + text.substr(last);
}

namespace {

// Rebinds `cur` to the child `part` (a key, a list index, or the `name` of a
// list item), creating mappings as needed.
YAML::Node descend(YAML::Node cur, const std::string& part, const std::string& override_text) {
  if (cur.IsSequence()) {
    for (std::size_t i = 0; i < cur.size(); ++i)
      if (std::to_string(i) == part || (cur[i].IsMap() && cur[i]["name"] && cur[i]["name"].Scalar() == part))
        return cur[i];
    fail("override '{}': no list item '{}' (use an index or an item's name)", override_text, part);
  }
  if (cur.IsScalar()) fail("override '{}': '{}' is inside a scalar value", override_text, part);
  return cur[part];
}

// Where yaml-cpp is lenient, a manifest must not be: a key written twice in
// one mapping (yaml-cpp keeps the first) and a quoted string never closed
// (yaml-cpp reads to the end of the file) are errors.
void checkStrictYaml(const YAML::Node& node, const std::string& text, const fs::path& file,
                     std::vector<YAML::Node>& ancestors) {
  if (node.IsMap() || node.IsSequence()) {
    // An alias can point at a mapping that contains it: a cycle every later
    // walk (merging, parsing) would follow forever.
    for (const auto& a : ancestors)
      if (a.is(node))
        fail("{}:{}: a YAML alias refers to a mapping or list that contains it (a cycle); copy the values instead",
             file.string(), node.Mark().line + 1);
    if (ancestors.size() >= 64) fail("{}:{}: the YAML nests more than 64 levels deep", file.string(), node.Mark().line + 1);
  }
  struct Push {
    std::vector<YAML::Node>& stack;
    Push(std::vector<YAML::Node>& s, const YAML::Node& n) : stack(s) { stack.push_back(n); }
    ~Push() { stack.pop_back(); }
  } push(ancestors, node);
  if (node.IsMap()) {
    std::map<std::string, int> seen;
    for (const auto& kv : node) {
      const int line = kv.first.Mark().line + 1;
      if (!kv.first.IsScalar() || kv.first.Scalar().empty())
        fail("{}:{}: a mapping key is empty or not a plain name; write `name: value`", file.string(), line);
      const std::string key = kv.first.Scalar();
      if (auto [it, fresh] = seen.emplace(key, line); !fresh)
        fail("{}:{}: key '{}' appears twice in one mapping (first on line {}); keep one", file.string(), line, key,
             it->second);
      checkStrictYaml(kv.first, text, file, ancestors);
      checkStrictYaml(kv.second, text, file, ancestors);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) checkStrictYaml(item, text, file, ancestors);
  } else if (node.IsScalar() && node.Tag() == "!") {
    // A quoted scalar: its closing quote must exist before the end of the file.
    const auto at = static_cast<std::size_t>(std::max(0, node.Mark().pos));
    if (at >= text.size() || (text[at] != '"' && text[at] != '\'')) return;
    const char quote = text[at];
    for (std::size_t i = at + 1; i < text.size(); ++i) {
      if (quote == '"' && text[i] == '\\') {
        ++i;
      } else if (text[i] == quote) {
        if (quote == '\'' && i + 1 < text.size() && text[i + 1] == '\'') ++i;  // '' is an escaped quote
        else return;
      }
    }
    fail("{}:{}: a quoted string opened here is never closed; add the closing {}", file.string(),
         node.Mark().line + 1, quote);
  }
}

void applyOverride(YAML::Node& root, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    fail("override '{}' must look like key.path=value (e.g. trials=10)", text);
  const std::string path = text.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(text.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    fail("override '{}': value is not valid YAML ({})", text, e.msg);
  }
  std::vector<YAML::Node> ancestors;
  checkStrictYaml(value, text.substr(eq + 1), "command-line override '" + text + "'", ancestors);
  addYamlSource(value, text, {}, true);
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
  YAML::Node cur = root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = descend(cur, parts[i], text);
    cur.reset(next);
  }
  if (cur.IsSequence()) {
    YAML::Node item = descend(cur, parts.back(), text);
    item = value;
  } else {
    cur[parts.back()] = value;
  }
}

PluginUse parsePluginUse(YamlReader r, bool with_defence = false) {
  PluginUse use;
  if (with_defence && r.has("defence")) use.defence = std::make_shared<const PluginUse>(parsePluginUse(r.child("defence")));
  use.where = r.where();
  use.plugin = r.requireString("plugin");
  use.label = r.getString("name", use.plugin);
  YamlReader params = r.child("params");
  for (const auto& kv : params.node()) {
    const auto key = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
    if (key.empty())
      fail("{}: a parameter of plugin '{}' has an empty name; write `name: value`", locationOf(kv.first, r.file()),
           use.plugin);
    if (!kv.second.IsScalar())
      fail("{}: parameter '{}' must be a single value", locationOf(kv.second, r.file()), key);
    use.params[key] = toParamValue(kv.second);
    params.raw(key);
  }
  use.where = fmt::format("{} ({} '{}')", params.where(), use.plugin, use.label);
  use.base_dir = r.dirOf("params");
  for (const auto& kv : params.node()) use.param_dirs[kv.first.Scalar()] = params.dirOf(kv.first.Scalar());
  r.finish();
  return use;
}

std::vector<PluginUse> parsePluginList(YamlReader& parent, const std::string& key, bool with_defence = false) {
  YAML::Node list = parent.raw(key);
  std::vector<PluginUse> out;
  if (!list || list.IsNull()) return out;
  if (!list.IsSequence()) fail("{} must be a list of {{plugin: ..., params: ...}} entries", parent.where(key));
  for (std::size_t i = 0; i < list.size(); ++i)
    out.push_back(parsePluginUse(parent.item(list[i], fmt::format("{}{}.{}", parent.path().empty() ? "" : parent.path() + ".", key, i)), with_defence));
  return out;
}

fs::path resolvePath(const std::string& text, const fs::path& base) {
  if (text.empty()) return {};
  fs::path p = expandEnv(text);
  return p.is_absolute() ? p : (base / p).lexically_normal();
}

// Each path resolves against the folder of the file that wrote it.
TraverseSpec parseTraverse(YamlReader r) {
  TraverseSpec t;
  t.where = r.where();
  t.images = resolvePath(r.getString("images", ""), r.dirOf("images"));
  t.glob = r.getString("glob", "*");
  t.features = resolvePath(r.getString("features", ""), r.dirOf("features"));
  t.positions = resolvePath(r.getString("positions", ""), r.dirOf("positions"));
  r.finish();
  return t;
}

DatasetSpec parseDataset(YamlReader r) {
  DatasetSpec d;
  d.where = r.where();
  d.name = r.getString("name", "dataset");
  d.reference = parseTraverse(r.child("reference"));
  d.query = parseTraverse(r.child("query"));
  if (r.has("calibration")) d.calibration = parseTraverse(r.child("calibration"));
  YamlReader pos = r.child("positions");
  d.positions_from = pos.getChoice("from", "frame_number", {"frame_number", "index", "csv"});
  d.frame_pattern = pos.getString("pattern", d.frame_pattern);
  d.scale = pos.getDouble("scale", 1.0, 1e-12, 1e12);
  d.unit = pos.getString("unit", "frames");
  d.unit_note = pos.getString("unit_note", "");
  pos.finish();
  d.tolerance = r.getDouble("tolerance", 1.0, 0.0, 1e12);
  d.stride = static_cast<int>(r.getInt("stride", 1, 1, 1000000));
  r.finish();
  return d;
}

ScenarioSpec parseScenario(YamlReader r) {
  ScenarioSpec s;
  s.zones = static_cast<int>(r.getInt("zones", s.zones, 1, 1000000));
  YAML::Node states = r.raw("states");
  if (states && !states.IsNull()) {
    if (!states.IsSequence() || states.size() < 1)
      fail("{} must be a list of {{name: ..., advance: ...}}", r.where("states"));
    s.states.clear();
    for (std::size_t i = 0; i < states.size(); ++i) {
      YamlReader st = r.item(states[i], fmt::format("scenario.states.{}", i));
      s.states.push_back({st.requireString("name"), static_cast<int>(st.getInt("advance", 1, 1, 1000000))});
      st.finish();
    }
  }
  s.initial_state = r.getString("initial_state", s.states.back().name);
  bool known = false;
  for (const auto& st : s.states) known = known || st.name == s.initial_state;
  if (!known) fail("{}: initial_state '{}' is not one of scenario.states", r.where("initial_state"), s.initial_state);
  YamlReader p = r.child("attack_probability");
  s.attack_probability_safe = p.getDouble("safe", s.attack_probability_safe, 0, 1);
  s.attack_probability_unsafe = p.getDouble("unsafe", s.attack_probability_unsafe, 0, 1);
  p.finish();
  s.rejected_estimate = r.getEnum("rejected_estimate", s.rejected_estimate);
  s.zone_allocation = r.getEnum("zone_allocation", s.zone_allocation);
  YamlReader odo = r.child("odometry");
  s.odometry.drift = odo.getDouble("drift", s.odometry.drift, 0.0, 1.0);
  s.odometry.jitter = odo.getDouble("jitter", s.odometry.jitter, 0.0, 1.0);
  odo.finish();
  YamlReader motion = r.child("motion");
  s.motion.speed = motion.getDouble("speed", s.motion.speed, 0.0, 0.5);
  s.motion.segment = motion.getDouble("segment", s.motion.segment, 0.0, 1.0);
  motion.finish();
  s.start_known = r.getChoice("start", s.start_known ? "known" : "unknown", {"known", "unknown"}) == "known";
  r.finish();
  return s;
}

CalibrationSpec parseCalibration(YamlReader r) {
  CalibrationSpec c;
  c.share = r.getDouble("share", c.share, 0.01, 0.99);
  c.block = static_cast<int>(r.getInt("block", c.block, 1, 1000000));
  c.passes = static_cast<int>(r.getInt("passes", c.passes, 1, 1000));
  c.held_out_family = r.getString("held_out_family", "");
  c.loop_scores_evaluation = r.getChoice("loop_scores", "all", {"all", "evaluation"}) == "evaluation";
  c.folds = static_cast<int>(r.getInt("folds", 0, 0, 1000));
  c.fold = static_cast<int>(r.getInt("fold", 0, 0, 999));
  if (c.folds > 1 && c.fold >= c.folds)
    fail("{}: calibration.fold {} is not one of the {} folds (0..{})", r.where("fold"), c.fold, c.folds, c.folds - 1);
  r.finish();
  return c;
}

DetectorEvaluationSpec parseEvaluation(YamlReader r) {
  DetectorEvaluationSpec e;
  e.fractions = r.getDoubleList("fractions", e.fractions, 1e-9, 1.0);
  e.target_fpr = r.getDoubleList("target_fpr", e.target_fpr, 1e-9, 1.0);
  e.bootstrap = static_cast<int>(r.getInt("bootstrap", e.bootstrap, 0, 1000000));
  r.finish();
  return e;
}

}  // namespace

namespace {
// `over` laid on `base`: mappings merge key by key, anything else replaces.
// Values are shared, not cloned, so each keeps its source (file and line) for
// error messages and for resolving the relative paths it holds.
YAML::Node deepMerge(const YAML::Node& base, const YAML::Node& over) {
  if (!base.IsMap() || !over.IsMap()) return over;
  YAML::Node out(YAML::NodeType::Map);
  for (const auto& kv : base) out[kv.first.Scalar()] = kv.second;
  for (const auto& kv : over) {
    const std::string key = kv.first.Scalar();
    const YAML::Node& merged = out;
    out[key] = merged[key].IsDefined() ? deepMerge(merged[key], kv.second) : kv.second;
  }
  return out;
}

YAML::Node loadYamlFile(const fs::path& file, int depth) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) fail("manifest '{}' does not exist", file.string());
  if (depth > 8) fail("{}: 'base' manifests nest more than 8 deep (a cycle?)", file.string());
  YAML::Node root;
  try {
    const std::string text = readFile(file);
    root = YAML::Load(text);
    std::vector<YAML::Node> ancestors;
    checkStrictYaml(root, text, file, ancestors);
  } catch (const YAML::Exception& e) {
    fail("{}:{}:{}: YAML syntax error: {}", file.string(), e.mark.line + 1, e.mark.column + 1, e.msg);
  }
  if (!root.IsMap()) fail("{}: a manifest must be a YAML mapping (key: value lines)", file.string());
  addYamlSource(root, file.string(), file.has_parent_path() ? file.parent_path() : fs::path("."), false);
  if (YAML::Node bases = static_cast<const YAML::Node&>(root)["base"]) {
    // Shared settings: the base files' keys (later bases win), then this file's.
    // A relative path resolves against the folder of the file that wrote it.
    std::vector<std::string> list;
    if (bases.IsScalar()) list.push_back(bases.Scalar());
    else if (bases.IsSequence())
      for (const auto& b : bases) {
        if (!b.IsScalar()) fail("{}: each 'base' entry must be a file name", locationOf(b, file));
        list.push_back(b.Scalar());
      }
    else fail("{}: 'base' must be a file name or a list of them", locationOf(bases, file));
    YAML::Node merged(YAML::NodeType::Map);
    for (const auto& b : list) merged = deepMerge(merged, loadYamlFile(resolvePath(b, file.parent_path()), depth + 1));
    root.remove("base");
    root = deepMerge(merged, root);
  }
  return root;
}
}  // namespace

YAML::Node loadManifestYaml(const fs::path& file, const std::vector<std::string>& overrides) {
  clearYamlSources();
  YAML::Node root = loadYamlFile(file, 0);
  for (const auto& o : overrides) applyOverride(root, o);
  return root;
}

namespace {

void emitPluginUse(YAML::Emitter& out, const PluginUse& use) {
  out << YAML::BeginMap << YAML::Key << "plugin" << YAML::Value << use.plugin << YAML::Key << "name"
      << YAML::Value << use.label << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : use.params) out << YAML::Key << k << YAML::Value << toString(v);
  out << YAML::EndMap;
  if (use.defence) {
    out << YAML::Key << "defence" << YAML::Value;
    emitPluginUse(out, *use.defence);
  }
  out << YAML::EndMap;
}

void emitPluginList(YAML::Emitter& out, const std::vector<PluginUse>& uses) {
  out << YAML::BeginSeq;
  for (const auto& u : uses) emitPluginUse(out, u);
  out << YAML::EndSeq;
}

void emitTraverse(YAML::Emitter& out, const char* key, const TraverseSpec& t) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "images" << YAML::Value << t.images.string() << YAML::Key << "glob" << YAML::Value << t.glob;
  out << YAML::Key << "features" << YAML::Value << t.features.string();
  out << YAML::Key << "positions" << YAML::Value << t.positions.string() << YAML::EndMap;
}

void emitDataset(YAML::Emitter& out, const DatasetSpec& d) {
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << d.name;
  emitTraverse(out, "reference", d.reference);
  emitTraverse(out, "query", d.query);
  if (d.hasCalibration()) emitTraverse(out, "calibration", d.calibration);
  out << YAML::Key << "positions" << YAML::Value << YAML::BeginMap << YAML::Key << "from" << YAML::Value
      << d.positions_from << YAML::Key << "pattern" << YAML::Value << d.frame_pattern << YAML::Key << "scale"
      << YAML::Value << d.scale << YAML::Key << "unit" << YAML::Value << d.unit << YAML::Key << "unit_note"
      << YAML::Value << d.unit_note << YAML::EndMap;
  out << YAML::Key << "tolerance" << YAML::Value << d.tolerance << YAML::Key << "stride" << YAML::Value << d.stride
      << YAML::EndMap;
}

void parseAttacks(YamlReader attacks, AttackSpec& a) {
  a.space = attacks.getEnum("space", a.space);
  auto fraction = attacks.getDoubleList("fraction", {a.fraction_min, a.fraction_max}, 0.0, 1.0);
  if (fraction.size() != 2 || fraction[0] > fraction[1] || fraction[0] <= 0.0)
    fail("{} must be [min, max] with 0 < min <= max <= 1", attacks.where("fraction"));
  a.fraction_min = fraction[0];
  a.fraction_max = fraction[1];
  a.list = parsePluginList(attacks, "list");
  attacks.finish();
}

void emitAttacks(YAML::Emitter& out, const AttackSpec& a) {
  out << YAML::BeginMap << YAML::Key << "space" << YAML::Value << toString(a.space) << YAML::Key << "fraction"
      << YAML::Value << YAML::Flow << YAML::BeginSeq << a.fraction_min << a.fraction_max << YAML::EndSeq
      << YAML::Key << "list" << YAML::Value;
  emitPluginList(out, a.list);
  out << YAML::EndMap;
}

void emitScenario(YAML::Emitter& out, const ScenarioSpec& s) {
  out << YAML::BeginMap << YAML::Key << "zones" << YAML::Value << s.zones << YAML::Key << "states" << YAML::Value
      << YAML::BeginSeq;
  for (const auto& state : s.states)
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << state.name << YAML::Key
        << "advance" << YAML::Value << state.advance << YAML::EndMap;
  out << YAML::EndSeq << YAML::Key << "initial_state" << YAML::Value << s.initial_state;
  out << YAML::Key << "attack_probability" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "safe"
      << YAML::Value << s.attack_probability_safe << YAML::Key << "unsafe" << YAML::Value
      << s.attack_probability_unsafe << YAML::EndMap;
  out << YAML::Key << "rejected_estimate" << YAML::Value << toString(s.rejected_estimate);
  out << YAML::Key << "zone_allocation" << YAML::Value << toString(s.zone_allocation);
  out << YAML::Key << "odometry" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "drift"
      << YAML::Value << s.odometry.drift << YAML::Key << "jitter" << YAML::Value << s.odometry.jitter
      << YAML::EndMap;
  out << YAML::Key << "motion" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "speed"
      << YAML::Value << s.motion.speed << YAML::Key << "segment" << YAML::Value << s.motion.segment << YAML::EndMap;
  out << YAML::Key << "start" << YAML::Value << (s.start_known ? "known" : "unknown") << YAML::EndMap;
}

void parseMethods(YamlReader& r, const char* key, std::vector<MethodSpec>& out) {
  YAML::Node methods = r.raw(key);
  if (methods && methods.IsSequence()) {
    for (std::size_t i = 0; i < methods.size(); ++i) {
      YamlReader mr = r.item(methods[i], fmt::format("{}.{}", key, i));
      MethodSpec method;
      method.name = mr.requireString("name");
      if (mr.has("detector")) method.detector = parsePluginUse(mr.child("detector"));
      if (!mr.has("navigator")) fail("{}: method '{}' needs a navigator", mr.where(), method.name);
      method.navigator = parsePluginUse(mr.child("navigator"));
      if (mr.has("matcher")) method.matcher = parsePluginUse(mr.child("matcher"));
      if (mr.has("defence")) method.defence = parsePluginUse(mr.child("defence"));
      method.matched_simulation = mr.getBool("matched_simulation", false);
      if (method.matched_simulation && !method.detector)
        fail("{}: method '{}' has matched_simulation but no detector to match", mr.where("matched_simulation"),
             method.name);
      mr.finish();
      for (const auto& other : out)
        if (other.name == method.name) fail("{}: two methods are named '{}'", mr.where("name"), method.name);
      out.push_back(std::move(method));
    }
  } else if (methods && !methods.IsNull()) {
    fail("{} must be a list of methods", r.where(key));
  }
}

void emitMethods(YAML::Emitter& out, const std::vector<MethodSpec>& methods) {
  out << YAML::BeginSeq;
  for (const auto& method : methods) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << method.name;
    if (method.detector) {
      out << YAML::Key << "detector" << YAML::Value;
      emitPluginUse(out, *method.detector);
    }
    out << YAML::Key << "navigator" << YAML::Value;
    emitPluginUse(out, method.navigator);
    for (const auto& [key, use] : {std::pair{"matcher", &method.matcher}, std::pair{"defence", &method.defence}})
      if (*use) {
        out << YAML::Key << key << YAML::Value;
        emitPluginUse(out, **use);
      }
    if (method.matched_simulation) out << YAML::Key << "matched_simulation" << YAML::Value << true;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

void parseAblation(YamlReader ablation, AblationSpec& a) {
  a.with_paradigm = ablation.getBool("with_paradigm", a.with_paradigm);
  a.trials = static_cast<int>(ablation.getInt("trials", a.trials, 1, 100000));
  a.fractions = ablation.getDoubleList("fractions", a.fractions, 1e-9, 1.0);
  a.choose = ablation.getEnum("choose", a.choose);
  ablation.finish();
}

void emitAblation(YAML::Emitter& out, const AblationSpec& a) {
  out << YAML::BeginMap << YAML::Key << "with_paradigm" << YAML::Value << a.with_paradigm << YAML::Key << "trials"
      << YAML::Value << a.trials << YAML::Key << "fractions" << YAML::Value << YAML::Flow << a.fractions
      << YAML::Key << "choose" << YAML::Value << toString(a.choose) << YAML::EndMap;
}

// Every top-level manifest key, once: how it is read and how it is written
// into the resolved manifest (stored with each run and hashed into its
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
      {"kind",
       [](YamlReader& r, const char* k, Manifest& m) {
         m.kind = r.getEnum(k, m.kind);
       },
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
      {"report", [](YamlReader& r, const char* k, Manifest& m) { m.report = r.getBool(k, true); },
       [](E& out, const Manifest& m) { out << m.report; }},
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
      {"metrics",
       [](YamlReader& r, const char* k, Manifest& m) {
         YamlReader metrics = r.child(k);
         m.lov_threshold = metrics.getDouble("lov_threshold", m.lov_threshold, 0.0, 1.0);
         metrics.finish();
       },
       [](E& out, const Manifest& m) {
         out << YAML::BeginMap << YAML::Key << "lov_threshold" << YAML::Value << m.lov_threshold << YAML::EndMap;
       }},
      {"ablation", [](YamlReader& r, const char* k, Manifest& m) { parseAblation(r.child(k), m.ablation); },
       [](E& out, const Manifest& m) { emitAblation(out, m.ablation); }},
      {"calibration", [](YamlReader& r, const char* k, Manifest& m) { m.calibration = parseCalibration(r.child(k)); },
       [](E& out, const Manifest& m) {
         out << YAML::Flow << YAML::BeginMap << YAML::Key << "share" << YAML::Value << m.calibration.share
             << YAML::Key << "block" << YAML::Value << m.calibration.block << YAML::Key << "passes" << YAML::Value
             << m.calibration.passes << YAML::Key << "held_out_family" << YAML::Value << m.calibration.held_out_family
             << YAML::Key << "loop_scores" << YAML::Value << (m.calibration.loop_scores_evaluation ? "evaluation" : "all")
             << YAML::Key << "folds" << YAML::Value << m.calibration.folds << YAML::Key << "fold" << YAML::Value
             << m.calibration.fold
             << YAML::EndMap;
       }},
      {"evaluation", [](YamlReader& r, const char* k, Manifest& m) { m.evaluation = parseEvaluation(r.child(k)); },
       [](E& out, const Manifest& m) {
         out << YAML::BeginMap << YAML::Key << "fractions" << YAML::Value << YAML::Flow << m.evaluation.fractions
             << YAML::Key << "target_fpr" << YAML::Value << YAML::Flow << m.evaluation.target_fpr << YAML::Key
             << "bootstrap" << YAML::Value << m.evaluation.bootstrap << YAML::EndMap;
       }},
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

std::vector<SweepPoint> sweepPoints(const fs::path& file, const std::vector<std::string>& overrides) {
  return expandSweep(loadManifestYaml(file, overrides), file);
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

std::vector<SweepPoint> expandSweep(const YAML::Node& root, const fs::path& file) {
  constexpr int kMaxSweepPoints = 10000;
  std::vector<SweepPoint> points{{"", {}}};
  YAML::Node sweep = root["sweep"];
  if (!sweep || sweep.IsNull()) return points;
  if (!sweep.IsMap()) fail("{}: 'sweep' must map key paths to lists of values", locationOf(sweep, file));
  for (const auto& kv : sweep) {
    const std::string key = kv.first.as<std::string>();
    std::vector<std::string> values;
    if (kv.second.IsSequence()) {
      for (const auto& v : kv.second) {
        YAML::Emitter e;
        e << YAML::Flow << v;
        values.push_back(e.c_str());
      }
    } else if (kv.second.IsMap() && kv.second["range"]) {
      const auto range = kv.second["range"];
      if (!range.IsSequence() || range.size() != 3)
        fail("{}: sweep '{}' range must be [start, stop, step]", locationOf(range, file), key);
      double start = 0, stop = 0, step = 0;
      try {
        start = range[0].as<double>(), stop = range[1].as<double>(), step = range[2].as<double>();
      } catch (const YAML::Exception&) {
        fail("{}: sweep '{}' range must be three numbers [start, stop, step]", locationOf(range, file), key);
      }
      if (!std::isfinite(start) || !std::isfinite(stop) || !std::isfinite(step) || !(step > 0) || stop < start)
        fail("{}: sweep '{}' range needs finite numbers with step > 0 and stop >= start", locationOf(range, file), key);
      const double count = std::floor((stop - start) / step + 1e-9) + 1;
      if (count > kMaxSweepPoints)
        fail("{}: sweep '{}' range has {:.0f} values; at most {} runs are allowed -- use a larger step",
             locationOf(range, file), key, count, kMaxSweepPoints);
      for (int i = 0; i < static_cast<int>(count); ++i) values.push_back(fmt::format("{:.10g}", start + i * step));
    } else {
      fail("{}: sweep '{}' must be a list of values or {{range: [start, stop, step]}}", locationOf(kv.second, file), key);
    }
    if (values.empty()) fail("{}: sweep '{}' has no values", locationOf(kv.second, file), key);
    if (static_cast<double>(points.size()) * static_cast<double>(values.size()) > kMaxSweepPoints)
      fail("{}: the sweep grid reaches {} x {} runs at '{}'; at most {} are allowed -- split the study into "
           "several manifests",
           locationOf(kv.second, file), points.size(), values.size(), key, kMaxSweepPoints);
    std::vector<SweepPoint> next;
    for (const auto& p : points)
      for (const auto& v : values) {
        SweepPoint q = p;
        q.label += (q.label.empty() ? "" : ",") + key + "=" + v;
        q.overrides.push_back(key + "=" + v);
        next.push_back(std::move(q));
      }
    points = std::move(next);
  }
  return points;
}

}  // namespace advpr
