// Runs manifests: manifest -> dataset -> descriptors (cached) -> attacks ->
// matching -> detector -> navigator -> metrics -> results. One run per sweep
// point, each in its own folder; a finished run (record.json with
// "complete": true and the same manifest hash) is skipped on restart.
#pragma once
#include <advpr/manifest.hpp>
#include <advpr/registry.hpp>

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace advpr {

struct RunOptions {
  std::vector<std::string> overrides;
  bool force = false;     // re-run finished runs
  bool multirun = false;  // -m: `key=a,b,c` overrides expand to one run per value (Hydra style)
  std::ostream* log = nullptr;
};

// Returns the output folder of every run (finished now or earlier).
std::vector<std::filesystem::path> runManifestFile(const std::filesystem::path& file, Registry& registry,
                                                   const RunOptions& options);
// Parses every sweep point and checks plugins, parameters and data paths
// without computing anything. Returns the number of runs it would make.
int validateManifestFile(const std::filesystem::path& file, Registry& registry,
                         const std::vector<std::string>& overrides);

// Trains the learned detectors of a manifest (first sweep point's settings
// with `overrides`); returns the model files written.
std::vector<std::filesystem::path> trainDetectorsFromManifest(const std::filesystem::path& file, Registry& registry,
                                                              const std::vector<std::string>& overrides,
                                                              std::ostream* log);

// Validated parameters of one plugin use (errors name the manifest location).
Params resolvePluginParams(const Registry& registry, PluginKind kind, const PluginUse& use);

// Fig. 2: the query image `query_index` and every image-space attack of the
// manifest applied to it at `fraction`, as one labelled grid image.
void writeAttackGrid(const std::filesystem::path& manifest, Registry& registry, const std::vector<std::string>& overrides,
                     int query_index, double fraction, const std::filesystem::path& out);

// Renders the report of a results folder with tools/report.py; false (and a
// message on `log`) when Python/matplotlib are unavailable.
bool renderReport(const std::filesystem::path& results_dir, std::ostream& log);

}  // namespace advpr
