// Each nested manifest section read from YAML and written back into the
// resolved manifest: plugin entries, dataset, scenario, calibration,
// evaluation, attacks, methods and ablation (config/manifest_sections.hpp).
#include "config/manifest_sections.hpp"

#include <advpr/match.hpp>

#include <algorithm>
#include <cmath>

namespace advpr {

namespace fs = std::filesystem;

// A name that becomes part of file names (models, caches) and of printed
// tables: no path separator, no "." or "..", no control character (an ANSI
// escape would reach the terminal and table2.md), no space at either end (a
// CSV reader that trims would see another name).
std::string plainName(YamlReader& r, const std::string& key, const std::string& name) {
  const bool dots = name == "." || name == "..";
  const bool padded = !name.empty() && (name.front() == ' ' || name.back() == ' ');
  // A name is a word: it names files (no path), table cells (no CSV quote or comma, no Markdown '|') and terminal lines.
  const auto bad = std::find_if(name.begin(), name.end(), [](char c) {
    return c == '/' || c == '\\' || c == ',' || c == '"' || c == '|' || static_cast<unsigned char>(c) < 0x20 ||
           c == 0x7f;
  });
  if (name.empty() || dots || padded || bad != name.end()) {
    std::string shown;  // the name as it can be printed: control characters as \xNN
    for (char c : name.substr(0, 80))
      shown += static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? fmt::format("\\x{:02x}", static_cast<unsigned char>(c))
                                                                  : std::string(1, c);
    fail("{}: name '{}' must be a plain name (it names files and table cells): not empty, no '/', '\\', ',', '\"', "
         "'|', control characters, '.', '..' or a space at either end; e.g. my-method_2", r.where(key), shown);
  }
  return name;
}

PluginUse parsePluginUse(YamlReader r, EntryKeys keys) {
  PluginUse use;
  if (keys == EntryKeys::WithDefence && r.has("defence"))
    use.defence = std::make_shared<const PluginUse>(parsePluginUse(r.child("defence")));
  if (keys == EntryKeys::WithThreatModel) {
    use.threat_model = r.getEnum("threat_model", ThreatModel::Oblivious);
    use.query_budget = static_cast<int>(r.getInt("query_budget", 0, 0, 1000000));
    if (use.threat_model == ThreatModel::Oblivious && use.query_budget > 0)
      fail("{}: query_budget {} with threat_model oblivious; an oblivious attack never queries the robot -- declare "
           "threat_model: black_box, or drop query_budget", r.where("query_budget"), use.query_budget);
    if (use.threat_model == ThreatModel::BlackBox && use.query_budget == 0)
      fail("{}: threat_model black_box needs a query_budget (probes of the deployed robot per attacked step, >= 1)",
           r.where("threat_model"));
  }
  use.where = r.where();
  use.plugin = r.requireString("plugin");
  use.plugin_where = fmt::format("{} ({} '{}')", r.where("plugin"), use.plugin, r.getString("name", use.plugin));
  use.label = plainName(r, "name", r.getString("name", use.plugin));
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

std::vector<PluginUse> parsePluginList(YamlReader& parent, const std::string& key, EntryKeys keys) {
  YAML::Node list = parent.raw(key);
  std::vector<PluginUse> out;
  if (!list || list.IsNull()) return out;
  if (!list.IsSequence()) fail("{} must be a list of {{plugin: ..., params: ...}} entries", parent.where(key));
  for (std::size_t i = 0; i < list.size(); ++i) {
    YamlReader item = parent.item(list[i], fmt::format("{}{}.{}", parent.path().empty() ? "" : parent.path() + ".", key, i));
    PluginUse use = parsePluginUse(item, keys);
    // Two entries of one name made one table row of two (and one model file for both).
    for (const auto& other : out)
      if (other.label == use.label)
        fail("{}: two entries are named '{}' (the second {}); give each its own `name:`", item.where("name"),
             use.label, use.where);
    out.push_back(std::move(use));
  }
  return out;
}

fs::path resolvePath(const std::string& text, const fs::path& base, const std::string& where) {
  if (text.empty()) return {};
  fs::path p = expandEnv(text, where);
  return p.is_absolute() ? p : (base / p).lexically_normal();
}

void emitPluginUse(YAML::Emitter& out, const PluginUse& use) {
  out << YAML::BeginMap << YAML::Key << "plugin" << YAML::Value << use.plugin << YAML::Key << "name"
      << YAML::Value << use.label << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : use.params) out << YAML::Key << k << YAML::Value << toString(v);
  out << YAML::EndMap;
  if (use.defence) {
    out << YAML::Key << "defence" << YAML::Value;
    emitPluginUse(out, *use.defence);
  }
  if (use.threat_model != ThreatModel::Oblivious)  // only when declared: an oblivious run's resolved manifest is as before
    out << YAML::Key << "threat_model" << YAML::Value << toString(use.threat_model) << YAML::Key << "query_budget"
        << YAML::Value << use.query_budget;
  out << YAML::EndMap;
}

void emitPluginList(YAML::Emitter& out, const std::vector<PluginUse>& uses) {
  out << YAML::BeginSeq;
  for (const auto& u : uses) emitPluginUse(out, u);
  out << YAML::EndSeq;
}

void parseMethods(YamlReader& r, const char* key, std::vector<MethodSpec>& out) {
  YAML::Node methods = r.raw(key);
  if (methods && methods.IsSequence()) {
    for (std::size_t i = 0; i < methods.size(); ++i) {
      YamlReader mr = r.item(methods[i], fmt::format("{}.{}", key, i));
      MethodSpec method;
      method.name = plainName(mr, "name", mr.requireString("name"));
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

namespace {

// A path, resolved against the folder of the file that wrote it.
template <typename S>
Field<S> path(const char* key, fs::path S::*m) {
  return {key, [m](YamlReader& r, const std::string& k, S& s) { s.*m = resolvePath(r.getString(k, ""), r.dirOf(k), r.where(k)); },
          [m](YAML::Emitter& out, const S& s) { out << (s.*m).string(); }};
}

// No list empty, no value twice: found when the manifest is read, not after
// computing (an empty list failed in rocCurve; duplicates made duplicate keys).
void checkList(const YamlReader& r, const char* key, const std::vector<double>& list) {
  if (list.empty()) fail("{} is empty: give at least one value, e.g. [0.3]", r.where(key));
  for (std::size_t i = 0; i < list.size(); ++i)
    if (std::find(list.begin(), list.begin() + static_cast<long>(i), list[i]) != list.begin() + static_cast<long>(i))
      fail("{} lists {} twice; keep one", r.where(key), list[i]);
}

Field<ScenarioSpec> states() {
  return {"states",
          [](YamlReader& r, const std::string& k, ScenarioSpec& s) {
            YAML::Node states = r.raw(k);
            if (!states || states.IsNull()) return;
            if (!states.IsSequence() || states.size() < 1)
              fail("{} must be a list of {{name: ..., advance: ...}}", r.where(k));
            s.states.clear();
            for (std::size_t i = 0; i < states.size(); ++i) {
              YamlReader st = r.item(states[i], fmt::format("scenario.states.{}", i));
              const std::string name = plainName(st, "name", st.requireString("name"));
              for (const auto& other : s.states)
                if (other.name == name) fail("{}: two states are named '{}'; name each once", st.where("name"), name);
              s.states.push_back({name, static_cast<int>(st.getInt("advance", 1, 1, 1000000))});
              st.finish();
            }
          },
          [](YAML::Emitter& out, const ScenarioSpec& s) {
            out << YAML::BeginSeq;
            for (const auto& state : s.states)
              out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << state.name << YAML::Key
                  << "advance" << YAML::Value << state.advance << YAML::EndMap;
            out << YAML::EndSeq;
          }};
}

// The last state unless given; one of the states.
Field<ScenarioSpec> initialState() {
  return {"initial_state",
          [](YamlReader& r, const std::string& k, ScenarioSpec& s) {
            s.initial_state = r.getString(k, s.states.back().name);
            bool known = false;
            for (const auto& st : s.states) known = known || st.name == s.initial_state;
            if (!known) fail("{}: initial_state '{}' is not one of scenario.states", r.where(k), s.initial_state);
          },
          [](YAML::Emitter& out, const ScenarioSpec& s) { out << s.initial_state; }};
}

// [min, max] of the share of a query's features an attack changes.
Field<AttackSpec> fraction() {
  return {"fraction",
          [](YamlReader& r, const std::string& k, AttackSpec& a) {
            auto fraction = r.getDoubleList(k, {a.fraction_min, a.fraction_max}, 0.0, 1.0);
            if (fraction.size() != 2 || fraction[0] > fraction[1] || fraction[0] <= 0.0)
              fail("{} must be [min, max] with 0 < min <= max <= 1", r.where(k));
            a.fraction_min = fraction[0];
            a.fraction_max = fraction[1];
          },
          [](YAML::Emitter& out, const AttackSpec& a) { emitNumbers(out, {a.fraction_min, a.fraction_max}); }};
}

}  // namespace

const Section<TraverseSpec>& traverseSection() {
  using T = TraverseSpec;
  // A bag's keys are written only for a bag traverse: a folder's resolved manifest stays as it was.
  auto forBag = [](Field<T> f) {
    f.written = [](const T& t) { return !t.bag.empty(); };
    return f;
  };
  static const Section<T> table{
      {path("images", &T::images), field::text("glob", &T::glob), path("features", &T::features),
       path("positions", &T::positions), forBag(path("bag", &T::bag)), forBag(field::text("image_topic", &T::image_topic)),
       forBag(field::text("pose_topic", &T::pose_topic)), forBag(field::text("odometry_topic", &T::odometry_topic)),
       forBag(field::real("sync_tolerance", &T::sync_tolerance, 1e-6, 60.0))},
      false, &T::where};
  return table;
}

namespace {
// dataset.calibration: read only where given, written only where set.
Field<DatasetSpec> calibrationTraverse() {
  Field<DatasetSpec> f = field::section("calibration", &DatasetSpec::calibration, traverseSection());
  f.parse = [parse = f.parse](YamlReader& r, const std::string& k, DatasetSpec& d) {
    if (r.has(k)) parse(r, k, d);
  };
  f.written = [](const DatasetSpec& d) { return d.hasCalibration(); };
  return f;
}
}  // namespace

// dataset.max_pixels, written only where it differs from the default (a resolved manifest, and so
// every finished run's hash, stays as it was for the runs that leave it alone).
Field<DatasetSpec> maxPixels() {
  Field<DatasetSpec> f = field::integer("max_pixels", &DatasetSpec::max_pixels, 1, 4'000'000'000'000LL);
  f.written = [](const DatasetSpec& d) { return d.max_pixels != DatasetSpec{}.max_pixels; };
  return f;
}

const Section<DatasetSpec>& datasetSection() {
  using D = DatasetSpec;
  static const Section<D> positions{{field::oneOf("from", &D::positions_from, {"frame_number", "index", "csv", "bag", "utm"}),
                                     field::text("pattern", &D::frame_pattern), field::real("scale", &D::scale, 1e-12, 1e12),
                                     {"unit", [](YamlReader& r, const std::string& k, D& d) { d.unit = plainName(r, k, r.getString(k, d.unit)); },
                                      [](YAML::Emitter& out, const D& d) { out << d.unit; }},
                                     field::text("unit_note", &D::unit_note)}};
  static const Section<D> table{{{"name", [](YamlReader& r, const std::string& k, D& d) { d.name = plainName(r, k, r.getString(k, "dataset")); },
                                  [](YAML::Emitter& out, const D& d) { out << d.name; }},
                                 field::section("reference", &D::reference, traverseSection()),
                                 field::section("query", &D::query, traverseSection()), calibrationTraverse(),
                                 field::group("positions", positions), field::real("tolerance", &D::tolerance, 0.0, 1e12),
                                 field::integer("stride", &D::stride, 1, 1000000),
                                 maxPixels()},
                                false, &D::where};
  return table;
}

// scenario.odometry.source: simulated (the drift model) or recorded; written only when recorded, so the
// resolved manifests (and hashes) of simulated runs stay as they were.
Field<OdometrySpec> odometrySource() {
  Field<OdometrySpec> f = field::either("source", &OdometrySpec::recorded, {"simulated", "recorded"}, "recorded");
  f.written = [](const OdometrySpec& o) { return o.recorded; };
  return f;
}

const Section<ScenarioSpec>& scenarioSection() {
  using S = ScenarioSpec;
  static const Section<S> probability{{field::real("safe", &S::attack_probability_safe, 0, 1),
                                       field::real("unsafe", &S::attack_probability_unsafe, 0, 1)}, true};
  static const Section<OdometrySpec> odometry{{field::real("drift", &OdometrySpec::drift, 0.0, 1.0),
                                               field::real("jitter", &OdometrySpec::jitter, 0.0, 1.0),
                                               odometrySource()}, true};
  static const Section<MotionSpec> motion{{field::real("speed", &MotionSpec::speed, 0.0, 0.5),
                                           field::real("segment", &MotionSpec::segment, 0.0, 1.0)}, true};
  static const Section<S> table{{field::integer("zones", &S::zones, 1, 1000000), states(), initialState(),
                                 field::group("attack_probability", probability),
                                 field::named("rejected_estimate", &S::rejected_estimate),
                                 field::named("zone_allocation", &S::zone_allocation),
                                 field::section("odometry", &S::odometry, odometry), field::section("motion", &S::motion, motion),
                                 field::either("start", &S::start_known, {"known", "unknown"}, "known")}};
  return table;
}

const Section<CalibrationSpec>& calibrationSection() {
  using C = CalibrationSpec;
  static const Section<C> table{
      {field::real("share", &C::share, 0.01, 0.99), field::integer("block", &C::block, 1, 1000000),
       field::integer("passes", &C::passes, 1, 1000), field::text("held_out_family", &C::held_out_family),
       field::either("loop_scores", &C::loop_scores_evaluation, {"all", "evaluation"}, "evaluation"),
       field::integer("folds", &C::folds, 0, 1000), field::integer("fold", &C::fold, 0, 999),
       {"environments",
        [](YamlReader& r, const std::string& k, C& c) {
          for (const auto& p : r.getStringList(k)) {
            c.environments.push_back(resolvePath(p, r.dirOf(k), r.where(k)));
            std::error_code ec;
            if (!fs::is_regular_file(c.environments.back(), ec))
              fail("{}: calibration.environments names {}, which is not a manifest file ({}); give the path of "
                   "another environment's manifest, relative to this one", r.where(k), p,
                   c.environments.back().string());
          }
        },
        [](YAML::Emitter& out, const C& c) {
          out << YAML::Flow << YAML::BeginSeq;
          for (const auto& p : c.environments) out << p.string();
          out << YAML::EndSeq;
        },
        [](const C& c) { return !c.environments.empty(); }},
       {"attacks", [](YamlReader& r, const std::string& k, C& c) { c.attacks = parsePluginList(r, k); },
        [](YAML::Emitter& out, const C& c) { emitPluginList(out, c.attacks); },
        [](const C& c) { return !c.attacks.empty(); }}},
      true, nullptr,
      [](YamlReader& r, C& c) {
        if (c.folds <= 1 && c.fold > 0)  // it was ignored: the split stayed share/block
          fail("{}: calibration.fold {} picks one of calibration.folds, which is {}; set folds: N (2 or more) "
               "or drop fold", r.where("fold"), c.fold, c.folds);
        if (c.folds > 1 && c.fold >= c.folds)
          fail("{}: calibration.fold {} is not one of the {} folds (0..{})", r.where("fold"), c.fold, c.folds, c.folds - 1);
      }};
  return table;
}

const Section<DetectorEvaluationSpec>& evaluationSection() {
  using E = DetectorEvaluationSpec;
  // A 95% interval from fewer than 20 resamples is no interval (0 gave a zero-width "95% CI").
  static const Section<E> table{{field::reals("fractions", &E::fractions, 1e-9, 1.0),
                                 field::reals("target_fpr", &E::target_fpr, 1e-9, 1.0),
                                 field::integer("bootstrap", &E::bootstrap, 20, 1000000),
                                 field::either("thresholds", &E::thresholds_from_environments,
                                               {"tuning", "environments"}, "environments"),
                                 field::integer("threshold_queries", &E::threshold_queries, 0, 100000000)},
                                false, nullptr,
                                [](YamlReader& r, E& e) {
                                  checkList(r, "fractions", e.fractions);
                                  checkList(r, "target_fpr", e.target_fpr);
                                  if (e.thresholds_from_environments && e.threshold_queries > 0)
                                    fail("{}: evaluation.threshold_queries takes the first queries of this "
                                         "environment's tuning split, which thresholds: environments does not "
                                         "read; drop one of them", r.where("threshold_queries"));
                                }};
  return table;
}

const Section<AblationSpec>& ablationSection() {
  using A = AblationSpec;
  static const Section<A> table{{field::boolean("with_paradigm", &A::with_paradigm),
                                 field::integer("trials", &A::trials, 1, 100000),
                                 field::reals("fractions", &A::fractions, 1e-9, 1.0), field::named("choose", &A::choose)}};
  return table;
}

const Section<AttackSpec>& attacksSection() {
  static const Section<AttackSpec> table{
      {field::named("space", &AttackSpec::space), fraction(),
       {"list", [](YamlReader& r, const std::string& k, AttackSpec& a) { a.list = parsePluginList(r, k, EntryKeys::WithThreatModel); },
        [](YAML::Emitter& out, const AttackSpec& a) { emitPluginList(out, a.list); }}}};
  return table;
}

}  // namespace advpr
