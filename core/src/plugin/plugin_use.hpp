// Internal to libadvpr_core: a plugin instance built from its manifest use
// (advpr/plugin_use.hpp), with errors that name the manifest location.
#pragma once
#include <advpr/error.hpp>
#include <advpr/plugin_use.hpp>

#include <memory>

namespace advpr {

template <typename Interface>
std::unique_ptr<Interface> build(const Registry& registry, PluginKind kind, const PluginUse& use,
                                 const Params& params) {
  try {
    return registry.create<Interface>(kind, use.plugin, params);
  } catch (const Error& e) {
    fail("{}: {}", use.where, e.what());
  }
}

template <typename Interface>
std::unique_ptr<Interface> build(const Registry& registry, PluginKind kind, const PluginUse& use) {
  return build<Interface>(registry, kind, use, resolvePluginParams(registry, kind, use));
}

}  // namespace advpr
