#include "plugin/plugin_use.hpp"

#include <advpr/error.hpp>

#include "config/yaml_reader.hpp"

namespace advpr {

namespace fs = std::filesystem;

namespace {

Params resolveNow(const Registry& registry, PluginKind kind, const PluginUse& use) {
  const LoadedPlugin* plugin = registry.find(kind, use.plugin);
  if (!plugin) {
    std::vector<std::string> known;
    for (const auto* p : registry.list(kind)) known.push_back(p->info.name);
    fail("{}: no {} plugin named '{}' is loaded{} (known: {}); check the name or add its folder to "
         "plugin_path / ADVPR_PLUGIN_PATH{}",
         use.plugin_where.empty() ? use.where : use.plugin_where, toString(kind), use.plugin, didYouMean(use.plugin, known),
         known.empty() ? "none" : fmt::format("{}", fmt::join(known, ", ")), registry.leftOutNote());
  }
  auto given = use.params;
  for (const auto& spec : plugin->info.params) {
    auto it = given.find(spec.name);
    if (!spec.is_path || it == given.end() || it->second.index() != 3) continue;
    fs::path p = expandEnv(std::get<std::string>(it->second));
    const auto dir = use.param_dirs.count(spec.name) ? use.param_dirs.at(spec.name) : use.base_dir;
    if (!p.empty() && p.is_relative()) p = (dir / p).lexically_normal();
    it->second = p.string();
  }
  // Each given value checked where it was written (its manifest line, or the override that set it).
  for (const auto& [name, value] : given) {
    auto at = use.param_where.find(name);
    if (at == use.param_where.end()) continue;
    Params::resolve(plugin->info.params, {{name, value}}, at->second);
  }
  return Params::resolve(plugin->info.params, given, use.where);
}

}  // namespace

Params resolvePluginParams(const Registry& registry, PluginKind kind, const PluginUse& use) {
  if (use.resolved && use.resolved->from == resolutionKey(use)) return use.resolved->params;
  return resolveNow(registry, kind, use);
}

void resolvePluginUses(const Registry& registry, Manifest& m) {
  forEachPluginUse(m, [&](PluginKind kind, PluginUse& use) {
    use.resolved = std::make_shared<const PluginUse::Resolution>(
        PluginUse::Resolution{resolutionKey(use), resolveNow(registry, kind, use)});
  });
}

}  // namespace advpr
