// Internal to libadvpr_core (and its in-tree tests and fuzzers): the manifest
// steps that hand YAML nodes around. yaml-cpp is linked privately, so its
// types stay out of the installed headers.
#pragma once
#include "config/manifest.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

namespace advpr {

// Loads a manifest file with its base files and applies `overrides`.
YAML::Node loadManifestYaml(const std::filesystem::path& file, const std::vector<std::string>& overrides);
Manifest parseManifest(const YAML::Node& root, const std::filesystem::path& file);
// Hydra-style multirun: with -m, `key=a,b,c` (commas outside brackets and
// quotes) is a sweep over a, b and c; the other overrides apply to every run.
struct Multirun {
  std::vector<std::string> plain;                         // overrides for every run
  std::vector<std::pair<std::string, YAML::Node>> swept;  // key -> list of values
};
Multirun splitMultirun(const std::vector<std::string>& overrides, bool multirun);
// Cartesian product of the sweep block; one point with no overrides if absent.
std::vector<SweepPoint> expandSweep(const YAML::Node& root, const std::filesystem::path& file);

}  // namespace advpr
