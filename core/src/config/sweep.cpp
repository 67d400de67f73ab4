// Sweeps: the manifest's `sweep:` block as a Cartesian product of override
// points, and Hydra-style multirun overrides (-m key=a,b,c).
#include "config/manifest_yaml.hpp"
#include "config/yaml_reader.hpp"

#include "config/manifest.hpp"

#include <algorithm>

namespace advpr {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> splitTopLevelCommas(const std::string& text) {
  std::vector<std::string> values;
  int depth = 0;
  char quote = 0;
  std::string current;
  for (char c : text) {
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
  return values;
}

}  // namespace

Multirun splitMultirun(const std::vector<std::string>& overrides, bool multirun) {
  Multirun out;
  std::vector<std::string> keys;
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    if (eq != std::string::npos) keys.push_back(o.substr(0, eq));
    const auto values = multirun && eq != std::string::npos ? splitTopLevelCommas(o.substr(eq + 1))
                                                            : std::vector<std::string>{};
    if (values.size() < 2) {
      out.plain.push_back(o);
      continue;
    }
    YAML::Node list(YAML::NodeType::Sequence);
    for (const auto& v : values) {
      if (v.find_first_not_of(" \t") == std::string::npos)  // seed=1,,2 swept a null: the default seed
        fail("multirun override '{}': an empty value between commas; list each value once (key=a,b,c)", o);
      try {
        list.push_back(YAML::Load(v));
      } catch (const YAML::Exception& e) {
        fail("multirun override '{}': value '{}' is not valid YAML ({})", o, v, e.msg);
      }
    }
    out.swept.emplace_back(o.substr(0, eq), list);
  }
  // A swept key given again silently lost one list (seed=1,2 seed=3 swept 3 alone). A plain key given
  // twice: the later wins, as in Hydra (scripts append to a common command line).
  for (const auto& [key, values] : out.swept)
    if (std::count(keys.begin(), keys.end(), key) > 1)
      fail("multirun override '{}': the swept key is given more than once on the command line; give it once "
           "(-m sweeps the comma-separated values of one key=a,b,c)", key);
  return out;
}

SweptManifest sweepManifests(const fs::path& file, const std::vector<std::string>& overrides, bool multirun) {
  const Multirun split = splitMultirun(overrides, multirun);
  YAML::Node root = loadManifestYaml(file, split.plain);
  for (const auto& [key, values] : split.swept) root["sweep"][key] = values;
  const auto points = expandSweep(root, file);
  SweptManifest out;
  out.base = parseManifest(root, file);
  out.sweep = points.size() > 1;
  for (std::size_t i = 0; i < points.size(); ++i) {
    SweepRun run{points[i], split.plain, {}};
    run.overrides.insert(run.overrides.end(), points[i].overrides.begin(), points[i].overrides.end());
    if (out.sweep) run.overrides.push_back(fmt::format("output={}/run{:03d}", out.base.output.string(), i));
    // A single run without sweep overrides is the manifest parsed above.
    const bool as_base = points.size() == 1 && points[i].overrides.empty() && split.swept.empty();
    run.manifest = as_base ? out.base : parseManifest(loadManifestYaml(file, run.overrides), file);
    out.runs.push_back(std::move(run));
  }
  return out;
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
