// Shared by the tests and benchmarks: deterministic random inputs (the same
// generators the installed conformance suite uses) and the installed plugins.
#pragma once
#include <advpr/atomic_file.hpp>

#include "conformance/conformance.hpp"
#include "data/synthetic.hpp"
#include "plugin/registry.hpp"

#include <filesystem>

#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <sstream>
#include <string>

namespace test_support {
using advpr::conformance::randomImage;
using advpr::conformance::randomMatrix;

// Every plugin on the default path, loaded once per test binary.
inline advpr::Registry& plugins() {
  static advpr::Registry registry;
  if (registry.all().empty()) registry.loadDefault();
  return registry;
}

// An instance of plugin `name` with `params` over its defaults.
// (of the kind interface T declares).
template <typename T>
std::unique_ptr<T> make(const std::string& name, const std::map<std::string, advpr::ParamValue>& params = {}) {
  const auto* plugin = plugins().find(T::kPluginKind, name);
  if (!plugin)
    throw std::runtime_error(std::string("plugin ") + advpr::toString(T::kPluginKind) + " '" + name + "' not found");
  return plugins().create<T>(name, advpr::Params::resolve(plugin->info.params, params, "test"));
}

// A manifest beside a synthetic route of `frames` frames (work/route): its
// name, trials and dataset written here, `rest` (descriptors, attacks,
// methods, ...) appended. Returns the manifest's path.
inline std::filesystem::path routeManifest(const std::filesystem::path& work, const std::string& name, int frames,
                                           int trials, const std::string& rest) {
  std::filesystem::remove_all(work);
  advpr::generateSyntheticRoute(work / "route", {frames, 64, 48, 6, 7});
  const auto manifest = work / (name + ".yaml");
  advpr::writeFileAtomic(manifest, "name: " + name + "\ntrials: " + std::to_string(trials) + R"yaml(
output: out
report: false
dataset:
  reference: {images: route/reference, glob: "*.png"}
  query: {images: route/query, glob: "*.png"}
  positions: {from: frame_number, pattern: "frame-(\\d+)", unit: frames}
)yaml" + rest);
  return manifest;
}
// A key/value CSV (summary.csv, detector_evaluation.csv): every column but the last -> the last.
inline std::map<std::string, double> keyedValues(const std::filesystem::path& file) {
  std::map<std::string, double> out;
  std::istringstream in(advpr::readFile(file));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    const auto last = line.rfind(',');
    out[line.substr(0, last)] = std::atof(line.substr(last + 1).c_str());
  }
  return out;
}
}  // namespace test_support
