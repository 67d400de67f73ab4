// Shared by the tests and benchmarks: deterministic random inputs (the same
// generators the installed conformance suite uses) and the installed plugins.
#pragma once
#include <advpr/conformance.hpp>
#include <advpr/registry.hpp>

#include <map>
#include <memory>
#include <stdexcept>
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
template <typename T>
std::unique_ptr<T> make(advpr::PluginKind kind, const std::string& name,
                        const std::map<std::string, advpr::ParamValue>& params = {}) {
  const auto* plugin = plugins().find(kind, name);
  if (!plugin) throw std::runtime_error(std::string("plugin ") + advpr::toString(kind) + " '" + name + "' not found");
  return plugins().create<T>(kind, name, advpr::Params::resolve(plugin->info.params, params, "test"));
}
}  // namespace test_support
