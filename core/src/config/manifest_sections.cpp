// Each nested manifest section read from YAML and written back into the
// resolved manifest: plugin entries, dataset, scenario, calibration,
// evaluation, attacks, methods and ablation (config/manifest_sections.hpp).
#include "config/manifest_sections.hpp"

#include <type_traits>

#include <advpr/match.hpp>

#include <algorithm>
#include <cmath>

namespace advpr {

namespace fs = std::filesystem;

PluginUse parsePluginUse(YamlReader r, bool with_defence) {
  PluginUse use;
  if (with_defence && r.has("defence")) use.defence = std::make_shared<const PluginUse>(parsePluginUse(r.child("defence")));
  use.where = r.where();
  use.plugin = r.requireString("plugin");
  use.plugin_where = fmt::format("{} ({} '{}')", r.where("plugin"), use.plugin, r.getString("name", use.plugin));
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
  for (const auto& kv : params.node()) {
    use.param_dirs[kv.first.Scalar()] = params.dirOf(kv.first.Scalar());
    use.param_where[kv.first.Scalar()] = fmt::format("{} ({} '{}')", params.where(kv.first.Scalar()), use.plugin, use.label);
  }
  r.finish();
  return use;
}

std::vector<PluginUse> parsePluginList(YamlReader& parent, const std::string& key, bool with_defence) {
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
  // Found at validate time, not after computing (an empty list failed in rocCurve; duplicates made duplicate keys).
  auto checkList = [&](const char* key, const std::vector<double>& list) {
    if (list.empty()) fail("{} is empty: give at least one value, e.g. [0.3]", r.where(key));
    for (std::size_t i = 0; i < list.size(); ++i)
      if (std::find(list.begin(), list.begin() + static_cast<long>(i), list[i]) != list.begin() + static_cast<long>(i))
        fail("{} lists {} twice; keep one", r.where(key), list[i]);
  };
  checkList("fractions", e.fractions);
  checkList("target_fpr", e.target_fpr);
  // A 95% interval from fewer resamples is no interval (0 gave a zero-width "95% CI").
  e.bootstrap = static_cast<int>(r.getInt("bootstrap", e.bootstrap, 20, 1000000));
  r.finish();
  return e;
}

namespace {
// Numbers as their shortest round-trip text: 0.1, not yaml-cpp's 0.10000000000000001.
template <typename T>
auto num(T v) {
  if constexpr (std::is_floating_point_v<T>) return fmt::format("{}", v);
  else return v;
}
struct NumberList {
  const std::vector<double>& values;
};
YAML::Emitter& operator<<(YAML::Emitter& out, const NumberList& list) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double v : list.values) out << num(v);
  return out << YAML::EndSeq;
}
}  // namespace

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
      << YAML::Value << num(d.scale) << YAML::Key << "unit" << YAML::Value << d.unit << YAML::Key << "unit_note"
      << YAML::Value << d.unit_note << YAML::EndMap;
  out << YAML::Key << "tolerance" << YAML::Value << num(d.tolerance) << YAML::Key << "stride" << YAML::Value << d.stride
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
      << YAML::Value << YAML::Flow << YAML::BeginSeq << num(a.fraction_min) << num(a.fraction_max) << YAML::EndSeq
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
      << YAML::Value << num(s.attack_probability_safe) << YAML::Key << "unsafe" << YAML::Value
      << num(s.attack_probability_unsafe) << YAML::EndMap;
  out << YAML::Key << "rejected_estimate" << YAML::Value << toString(s.rejected_estimate);
  out << YAML::Key << "zone_allocation" << YAML::Value << toString(s.zone_allocation);
  out << YAML::Key << "odometry" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "drift"
      << YAML::Value << num(s.odometry.drift) << YAML::Key << "jitter" << YAML::Value << num(s.odometry.jitter)
      << YAML::EndMap;
  out << YAML::Key << "motion" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "speed"
      << YAML::Value << num(s.motion.speed) << YAML::Key << "segment" << YAML::Value << num(s.motion.segment) << YAML::EndMap;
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
      << YAML::Value << a.trials << YAML::Key << "fractions" << YAML::Value << NumberList{a.fractions}
      << YAML::Key << "choose" << YAML::Value << toString(a.choose) << YAML::EndMap;
}

// Every top-level manifest key, once: how it is read and how it is written

double parseMetrics(YamlReader metrics, double lov_threshold) {
  lov_threshold = metrics.getDouble("lov_threshold", lov_threshold, 0.0, 1.0);
  metrics.finish();
  return lov_threshold;
}

void emitMetrics(YAML::Emitter& out, double lov_threshold) {
  out << YAML::BeginMap << YAML::Key << "lov_threshold" << YAML::Value << num(lov_threshold) << YAML::EndMap;
}

void emitCalibration(YAML::Emitter& out, const CalibrationSpec& c) {
  out << YAML::Flow << YAML::BeginMap << YAML::Key << "share" << YAML::Value << num(c.share) << YAML::Key << "block"
      << YAML::Value << c.block << YAML::Key << "passes" << YAML::Value << c.passes << YAML::Key << "held_out_family"
      << YAML::Value << c.held_out_family << YAML::Key << "loop_scores" << YAML::Value
      << (c.loop_scores_evaluation ? "evaluation" : "all") << YAML::Key << "folds" << YAML::Value << c.folds
      << YAML::Key << "fold" << YAML::Value << c.fold << YAML::EndMap;
}

void emitEvaluation(YAML::Emitter& out, const DetectorEvaluationSpec& e) {
  out << YAML::BeginMap << YAML::Key << "fractions" << YAML::Value << NumberList{e.fractions} << YAML::Key
      << "target_fpr" << YAML::Value << NumberList{e.target_fpr} << YAML::Key << "bootstrap" << YAML::Value
      << e.bootstrap << YAML::EndMap;
}

}  // namespace advpr
