#include "config/yaml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>

namespace advpr {

namespace {
struct YamlSource {
  YAML::Node root;
  std::string label;  // file name, or the override text
  std::filesystem::path dir;
  bool is_override;
};
std::mutex sources_mutex;
std::vector<YamlSource>& sources() {
  static std::vector<YamlSource> list;
  return list;
}

bool contains(const YAML::Node& tree, const YAML::Node& n, int depth = 0) {
  if (tree.is(n)) return true;
  if (depth > 64) return false;  // cycles are rejected when loading; this is a guard
  if (tree.IsMap()) {
    for (const auto& kv : tree)
      if (contains(kv.first, n, depth + 1) || contains(kv.second, n, depth + 1)) return true;
  } else if (tree.IsSequence()) {
    for (const auto& item : tree)
      if (contains(item, n, depth + 1)) return true;
  }
  return false;
}

// The most recent source holding `n` (overrides are registered after files, so they win).
const YamlSource* sourceOf(const YAML::Node& n) {
  if (!n.IsDefined()) return nullptr;
  const auto& list = sources();
  for (auto it = list.rbegin(); it != list.rend(); ++it)
    if (contains(it->root, n)) return &*it;
  return nullptr;
}

}  // namespace

void clearYamlSources() {
  std::lock_guard<std::mutex> lock(sources_mutex);
  sources().clear();
}

void addYamlSource(const YAML::Node& root, std::string label, std::filesystem::path dir, bool is_override) {
  std::lock_guard<std::mutex> lock(sources_mutex);
  sources().push_back({root, std::move(label), std::move(dir), is_override});
}

std::string locationOf(const YAML::Node& n, const std::filesystem::path& file) {
  std::lock_guard<std::mutex> lock(sources_mutex);
  if (const YamlSource* s = sourceOf(n)) {
    if (s->is_override) return fmt::format("command-line override '{}'", s->label);
    return fmt::format("{}:{}", s->label, n.Mark().line + 1);
  }
  const auto mark = n.IsDefined() ? n.Mark() : YAML::Mark::null_mark();
  if (mark.line < 0) return file.string();
  return fmt::format("{}:{}", file.string(), mark.line + 1);
}

std::filesystem::path sourceDirOf(const YAML::Node& n, const std::filesystem::path& fallback) {
  std::lock_guard<std::mutex> lock(sources_mutex);
  const YamlSource* s = sourceOf(n);
  return s && !s->is_override ? s->dir : fallback;
}

YamlReader::YamlReader(YAML::Node node, std::string path, std::filesystem::path file)
    : node_(std::move(node)), path_(std::move(path)), file_(std::move(file)) {
  if (node_ && !node_.IsNull() && !node_.IsMap())
    fail("{}: key '{}' must be a mapping (key: value lines)", locationOf(node_, file_), path_);
}

std::string YamlReader::keyPath(const std::string& key) const {
  if (key.empty()) return path_;
  return path_.empty() ? key : path_ + "." + key;
}

std::string YamlReader::locate(const YAML::Node& n, const std::string& key) const {
  return fmt::format("{}: key '{}'", locationOf(n ? n : node_, file_), keyPath(key));
}

std::filesystem::path YamlReader::dirOf(const std::string& key) const {
  const std::filesystem::path fallback = file_.has_parent_path() ? file_.parent_path() : std::filesystem::path(".");
  if (!node_.IsMap()) return fallback;
  const YAML::Node& self = node_;
  const YAML::Node n = self[key];
  return n.IsDefined() ? sourceDirOf(n, fallback) : fallback;
}

std::string YamlReader::where(const std::string& key) const {
  if (!key.empty() && node_.IsMap() && node_[key]) return locate(node_[key], key);
  return locate(node_, key);
}

bool YamlReader::has(const std::string& key) const { return node_.IsMap() && node_[key] && !node_[key].IsNull(); }

YAML::Node YamlReader::raw(const std::string& key) {
  used_.insert(key);
  if (!node_.IsMap()) return YAML::Node();
  // A const lookup: yaml-cpp's non-const operator[] inserts a missing key,
  // which corrupts a map that a caller is iterating (found by fuzzing).
  const YAML::Node& self = node_;
  YAML::Node n = self[key];
  return n.IsDefined() ? n : YAML::Node();
}

YamlReader YamlReader::item(YAML::Node node, std::string path) const {
  return YamlReader(std::move(node), std::move(path), file_);
}

YamlReader YamlReader::child(const std::string& key) {
  YAML::Node n = raw(key);
  return YamlReader(n ? n : YAML::Node(YAML::NodeType::Map), keyPath(key), file_);
}

namespace {
template <typename T>
T scalarAs(const YAML::Node& n, const std::string& where, const char* type) {
  const std::string article = std::string("aeiou").find(type[0]) != std::string::npos ? "an" : "a";
  if (!n.IsScalar()) fail("{} must be {} {}, got a {}", where, article, type, n.IsSequence() ? "list" : "mapping");
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    fail("{} must be {} {}, got '{}'", where, article, type, n.Scalar());
  }
}
}  // namespace

std::string YamlReader::getString(const std::string& key, const std::string& def) {
  YAML::Node n = raw(key);
  if (!n || n.IsNull()) return def;
  return scalarAs<std::string>(n, where(key), "string");
}

std::string YamlReader::requireString(const std::string& key) {
  if (!has(key)) fail("{}: required key '{}' is missing", locate(node_, ""), keyPath(key));
  return getString(key, "");
}

std::int64_t YamlReader::getInt(const std::string& key, std::int64_t def, std::int64_t min, std::int64_t max) {
  YAML::Node n = raw(key);
  if (!n || n.IsNull()) return def;
  const auto v = scalarAs<std::int64_t>(n, where(key), "integer");
  if (v < min || v > max) fail("{} = {} is out of range [{}, {}]", where(key), v, min, max);
  return v;
}

double YamlReader::getDouble(const std::string& key, double def, double min, double max) {
  YAML::Node n = raw(key);
  if (!n || n.IsNull()) return def;
  const auto v = scalarAs<double>(n, where(key), "number");
  if (!std::isfinite(v) || v < min || v > max)
    fail("{} = {} is out of range [{}, {}]", where(key), v, min, max);
  return v;
}

bool YamlReader::getBool(const std::string& key, bool def) {
  YAML::Node n = raw(key);
  if (!n || n.IsNull()) return def;
  return scalarAs<bool>(n, where(key), "boolean (true/false)");
}

std::vector<double> YamlReader::getDoubleList(const std::string& key, std::vector<double> def, double min,
                                              double max) {
  YAML::Node n = raw(key);
  if (!n || n.IsNull()) return def;
  if (!n.IsSequence()) fail("{} must be a list of numbers like [0.1, 0.5]", where(key));
  std::vector<double> out;
  for (const auto& item : n) {
    const auto v = scalarAs<double>(item, where(key), "number");
    if (!std::isfinite(v) || v < min || v > max)
      fail("{}: value {} is out of range [{}, {}]", where(key), v, min, max);
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> YamlReader::getStringList(const std::string& key) {
  YAML::Node n = raw(key);
  if (!n || n.IsNull()) return {};
  if (n.IsScalar()) return {n.Scalar()};
  if (!n.IsSequence()) fail("{} must be a list of strings", where(key));
  std::vector<std::string> out;
  for (const auto& item : n) out.push_back(scalarAs<std::string>(item, where(key), "string"));
  return out;
}

std::string YamlReader::getChoice(const std::string& key, const std::string& def,
                                  const std::vector<std::string>& choices) {
  const std::string v = getString(key, def);
  for (const auto& c : choices)
    if (v == c) return v;
  fail("{} = '{}' is not one of: {}", where(key), v, fmt::join(choices, ", "));
}

void YamlReader::finish() const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const auto key = kv.first.as<std::string>();
    if (!used_.count(key)) {
      const std::vector<std::string> known(used_.begin(), used_.end());
      // The value node keeps its source (merged key nodes do not).
      fail("{}: unknown key '{}'{} (known here: {})", locationOf(kv.second.IsDefined() ? kv.second : kv.first, file_),
           keyPath(key), didYouMean(key, known), fmt::format("{}", fmt::join(known, ", ")));
    }
  }
}

ParamValue toParamValue(const YAML::Node& n) {
  const std::string& s = n.Scalar();
  if (n.Tag() != "!" ) {  // unquoted: infer the type as YAML does
    if (s == "true" || s == "True" || s == "false" || s == "False") return s[0] == 't' || s[0] == 'T';
    try {
      std::size_t pos;
      long long i = std::stoll(s, &pos);
      if (pos == s.size()) return static_cast<std::int64_t>(i);
    } catch (const std::exception&) {
    }
    try {
      std::size_t pos;
      double d = std::stod(s, &pos);
      if (pos == s.size()) return d;
    } catch (const std::exception&) {
    }
  }
  return s;
}

}  // namespace advpr
