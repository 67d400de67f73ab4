#include "yaml_reader.hpp"

#include <cmath>

namespace advpr {

std::string locationOf(const YAML::Node& n, const std::filesystem::path& file) {
  const auto mark = n.Mark();
  if (mark.line < 0) return fmt::format("{} (command-line override)", file.string());
  return fmt::format("{}:{}", file.string(), mark.line + 1);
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
  const std::string path = keyPath(key);
  for (const auto& o : *overridden_)
    if (path == o || path.rfind(o + ".", 0) == 0)
      return fmt::format("{} (command-line override {}): key '{}'", file_.string(), o, path);
  return fmt::format("{}: key '{}'", locationOf(n ? n : node_, file_), path);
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
  YamlReader out(std::move(node), std::move(path), file_);
  out.overridden_ = overridden_;
  return out;
}

YamlReader YamlReader::child(const std::string& key) {
  YAML::Node n = raw(key);
  YamlReader out(n ? n : YAML::Node(YAML::NodeType::Map), keyPath(key), file_);
  out.overridden_ = overridden_;
  return out;
}

namespace {
template <typename T>
T scalarAs(const YAML::Node& n, const std::string& where, const char* type) {
  if (!n.IsScalar()) fail("{} must be a {}, got a {}", where, type, n.IsSequence() ? "list" : "mapping");
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    fail("{} must be a {}, got '{}'", where, type, n.Scalar());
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
                                  std::initializer_list<const char*> choices) {
  const std::string v = getString(key, def);
  std::string list;
  for (const char* c : choices) {
    if (v == c) return v;
    list += (list.empty() ? "" : ", ") + std::string(c);
  }
  fail("{} = '{}' is not one of: {}", where(key), v, list);
}

void YamlReader::finish() const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const auto key = kv.first.as<std::string>();
    if (!used_.count(key)) {
      std::string known;
      for (const auto& k : used_) known += (known.empty() ? "" : ", ") + k;
      fail("{}: unknown key '{}' (known here: {})", locationOf(kv.first, file_), keyPath(key), known);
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
