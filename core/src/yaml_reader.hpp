// Typed, located access to one YAML mapping of a manifest. Every read records
// the key; finish() rejects the keys nobody read, so typos are errors.
#pragma once
#include <advpr/error.hpp>
#include <advpr/params.hpp>

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>

namespace advpr {

// Root key where loadManifestYaml lists the key paths set on the command line.
inline constexpr const char* kOverriddenKey = "__overridden__";

class YamlReader {
 public:
  // Errors about this key path (or below it) blame the command line.
  void markOverridden(const std::string& key_path) { overridden_->insert(key_path); }
  YamlReader(YAML::Node node, std::string path, std::filesystem::path file);

  // "file:line: key 'path.key'" for the given child (or this node).
  std::string where(const std::string& key = "") const;
  bool has(const std::string& key) const;
  YAML::Node raw(const std::string& key);  // marks used; may be null
  YamlReader child(const std::string& key);  // must be a mapping
  // A reader for a list item (or any node) under this one, same file and overrides.
  YamlReader item(YAML::Node node, std::string path) const;
  std::string getString(const std::string& key, const std::string& def);
  std::string requireString(const std::string& key);
  std::int64_t getInt(const std::string& key, std::int64_t def, std::int64_t min, std::int64_t max);
  double getDouble(const std::string& key, double def, double min, double max);
  bool getBool(const std::string& key, bool def);
  std::vector<double> getDoubleList(const std::string& key, std::vector<double> def, double min, double max);
  std::vector<std::string> getStringList(const std::string& key);
  std::string getChoice(const std::string& key, const std::string& def, std::initializer_list<const char*> choices);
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
  std::shared_ptr<std::set<std::string>> overridden_ = std::make_shared<std::set<std::string>>();
};

// A scalar converted to a ParamValue (bool, int, double or string).
ParamValue toParamValue(const YAML::Node& scalar);
// Location text for any node: "file:line" or "file (command-line override)".
std::string locationOf(const YAML::Node& n, const std::filesystem::path& file);

}  // namespace advpr
