// The command line of the plugin benchmarks (advpr_bench_descriptor,
// advpr_bench_attack): KIND's plugin NAME, an image size WIDTHxHEIGHT, and
// key=value pairs -- seconds=S and batch_images=B for the benchmark, the
// rest the plugin's parameters, typed by its own parameter table.
#pragma once
#include <advpr/error.hpp>

#include "plugin/registry.hpp"

#include <cstdio>
#include <map>
#include <memory>
#include <string>

namespace advpr::bench {

struct PluginArgs {
  int width = 0, height = 0;
  double seconds = 5.0;
  int batch_images = 1;
  Params params;
};

inline ParamValue typed(ParamType type, const std::string& text) {
  switch (type) {
    case ParamType::Bool: return text == "true" || text == "1";
    case ParamType::Int: return std::int64_t{std::stoll(text)};
    case ParamType::Double: return std::stod(text);
    case ParamType::String: break;
  }
  return text;
}

// argv[1] the plugin, argv[2] the size, then key=value.
inline PluginArgs parsePluginArgs(int argc, char** argv, const Registry& registry, PluginKind kind) {
  const std::string name = argv[1];
  PluginArgs a;
  if (std::sscanf(argv[2], "%dx%d", &a.width, &a.height) != 2 || a.width <= 0 || a.height <= 0)
    fail("size '{}' is not WIDTHxHEIGHT", argv[2]);
  const auto* plugin = registry.find(kind, name);
  if (!plugin) fail("no {} plugin '{}' on the plugin path", toString(kind), name);
  std::map<std::string, ParamValue> given;
  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto eq = arg.find('=');
    if (eq == std::string::npos) fail("argument '{}' is not key=value", arg);
    const std::string key = arg.substr(0, eq), value = arg.substr(eq + 1);
    if (key == "seconds") { a.seconds = std::stod(value); continue; }
    if (key == "batch_images") { a.batch_images = std::stoi(value); continue; }
    const ParamSpec* spec = nullptr;
    for (const auto& s : plugin->info.params)
      if (s.name == key) spec = &s;
    if (!spec) fail("plugin '{}' has no parameter '{}'", name, key);
    given[key] = typed(spec->type, value);
  }
  a.params = Params::resolve(plugin->info.params, given, "command line");
  return a;
}

}  // namespace advpr::bench
