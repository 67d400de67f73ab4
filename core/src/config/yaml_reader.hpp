// Typed, located access to one YAML mapping of a manifest. Every read records
// the key; finish() rejects the keys nobody read, so typos are errors.
#pragma once
#include "base/did_you_mean.hpp"
#include <advpr/error.hpp>
#include <advpr/params.hpp>

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace advpr {

class YamlReader {
 public:
  YamlReader(YAML::Node node, std::string path, std::filesystem::path file);

  // "file:line: key 'path.key'" for the given child (or this node).
  std::string where(const std::string& key = "") const;
  bool has(const std::string& key) const;
  YAML::Node raw(const std::string& key);  // marks used; may be null
  YamlReader child(const std::string& key);  // must be a mapping
  // The folder a relative path in `key` is relative to: that of the file
  // that wrote the value (a base file, say), or the manifest's for overrides.
  std::filesystem::path dirOf(const std::string& key) const;
  // A reader for a list item (or any node) under this one, same file.
  YamlReader item(YAML::Node node, std::string path) const;
  std::string getString(const std::string& key, const std::string& def);
  std::string requireString(const std::string& key);
  std::int64_t getInt(const std::string& key, std::int64_t def, std::int64_t min, std::int64_t max);
  double getDouble(const std::string& key, double def, double min, double max);
  bool getBool(const std::string& key, bool def);
  std::vector<double> getDoubleList(const std::string& key, std::vector<double> def, double min, double max);
  std::vector<std::string> getStringList(const std::string& key);
  std::string getChoice(const std::string& key, const std::string& def, const std::vector<std::string>& choices);
  // Modes become enums here, at the boundary, never string compares further in.
  template <typename Enum>
  // A name from the enum's table (advpr/enum_names.hpp).
  Enum getEnum(const std::string& key, Enum def) {
    const std::string v = getString(key, enumName(def));
    if (const auto e = enumFromName<Enum>(v)) return *e;
    fail("{} = '{}' is not one of: {}", where(key), v, fmt::join(enumNames<Enum>(), ", "));
  }
  // Keys of this mapping that were never read are errors.
  void finish() const;

  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }
  const std::filesystem::path& file() const { return file_; }

 private:
  std::string locate(const YAML::Node& n, const std::string& key) const;
  std::string keyPath(const std::string& key) const;
  YAML::Node node_;
  std::string path_;
  std::filesystem::path file_;
  std::set<std::string> used_;
};

// A scalar converted to a ParamValue (bool, int, double or string).
ParamValue toParamValue(const YAML::Node& scalar);

// Where manifest nodes came from. loadManifestYaml registers each file it
// reads and each command-line override, so an error names the file (a base
// file too) and line that wrote a value, or the override that set it.
void clearYamlSources();
void addYamlSource(const YAML::Node& root, std::string label, std::filesystem::path dir, bool is_override);
// Location text for any node: "file:line" or "command-line override 'k=v'";
// `file` (with the node's line) when the node's source is unknown.
std::string locationOf(const YAML::Node& n, const std::filesystem::path& file);
// The folder of the file that wrote `n`, or `fallback` (overrides, unknown).
std::filesystem::path sourceDirOf(const YAML::Node& n, const std::filesystem::path& fallback);

}  // namespace advpr
