// Internal to libadvpr_core: the nested sections of a manifest, each read
// from its YAML mapping (strictly: an unknown key is an error) and emitted
// into the resolved manifest. config/manifest.cpp's key table calls them.
#pragma once
#include "config/yaml_reader.hpp"

#include <advpr/manifest.hpp>

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

namespace advpr {

PluginUse parsePluginUse(YamlReader r, bool with_defence = false);
std::vector<PluginUse> parsePluginList(YamlReader& parent, const std::string& key, bool with_defence = false);
std::filesystem::path resolvePath(const std::string& text, const std::filesystem::path& base);
TraverseSpec parseTraverse(YamlReader r);
DatasetSpec parseDataset(YamlReader r);
ScenarioSpec parseScenario(YamlReader r);
CalibrationSpec parseCalibration(YamlReader r);
DetectorEvaluationSpec parseEvaluation(YamlReader r);
// metrics: {lov_threshold}, the only metric parameter a manifest sets.
double parseMetrics(YamlReader metrics, double lov_threshold);
void emitMetrics(YAML::Emitter& out, double lov_threshold);
void emitCalibration(YAML::Emitter& out, const CalibrationSpec& c);
void emitEvaluation(YAML::Emitter& out, const DetectorEvaluationSpec& e);
void emitPluginUse(YAML::Emitter& out, const PluginUse& use);
void emitPluginList(YAML::Emitter& out, const std::vector<PluginUse>& uses);
void emitTraverse(YAML::Emitter& out, const char* key, const TraverseSpec& t);
void emitDataset(YAML::Emitter& out, const DatasetSpec& d);
void parseAttacks(YamlReader attacks, AttackSpec& a);
void emitAttacks(YAML::Emitter& out, const AttackSpec& a);
void emitScenario(YAML::Emitter& out, const ScenarioSpec& s);
void parseMethods(YamlReader& r, const char* key, std::vector<MethodSpec>& out);
void emitMethods(YAML::Emitter& out, const std::vector<MethodSpec>& methods);
void parseAblation(YamlReader ablation, AblationSpec& a);
void emitAblation(YAML::Emitter& out, const AblationSpec& a);

}  // namespace advpr
