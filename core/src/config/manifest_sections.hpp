// Internal to libadvpr_core: the nested sections of a manifest, each a field
// table (config/field_table.hpp) read from its YAML mapping (strictly: an
// unknown key is an error) and emitted into the resolved manifest; plugin
// entries and methods, lists of entries, have a reader and a writer each.
// config/manifest.cpp's top-level table holds them.
#pragma once
#include "config/field_table.hpp"
#include "config/yaml_reader.hpp"

#include "config/manifest.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

namespace advpr {

// Which keys an entry may have beside plugin, name and params.
enum class EntryKeys { Plain, WithDefence, WithThreatModel };
// `name` checked as a word (a file name and a table cell), or an error naming `key` and the rule.
std::string plainName(YamlReader& r, const std::string& key, const std::string& name);
PluginUse parsePluginUse(YamlReader r, EntryKeys keys = EntryKeys::Plain);
std::vector<PluginUse> parsePluginList(YamlReader& parent, const std::string& key, EntryKeys keys = EntryKeys::Plain);
void emitPluginUse(YAML::Emitter& out, const PluginUse& use);
void emitPluginList(YAML::Emitter& out, const std::vector<PluginUse>& uses);
std::filesystem::path resolvePath(const std::string& text, const std::filesystem::path& base,
                                  const std::string& where = "");
void parseMethods(YamlReader& r, const char* key, std::vector<MethodSpec>& out);
void emitMethods(YAML::Emitter& out, const std::vector<MethodSpec>& methods);

// The nested sections' field tables.
const Section<TraverseSpec>& traverseSection();
const Section<DatasetSpec>& datasetSection();
const Section<ScenarioSpec>& scenarioSection();
const Section<CalibrationSpec>& calibrationSection();
const Section<DetectorEvaluationSpec>& evaluationSection();
const Section<AblationSpec>& ablationSection();
const Section<AttackSpec>& attacksSection();

}  // namespace advpr
