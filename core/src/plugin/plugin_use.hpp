// A plugin named by a manifest entry (PluginUse), resolved against the
// plugins loaded in a Registry: its parameters validated and typed, path
// parameters made absolute, and the instance built from them. Errors name
// the manifest location.
#pragma once
#include <advpr/error.hpp>
#include <advpr/params.hpp>

#include "config/manifest.hpp"
#include "plugin/registry.hpp"

#include <memory>

namespace advpr {

// Validated parameters of one plugin use (errors name the manifest location
// and the known plugins): the ones planning resolved (use.resolved), or
// resolved now for an entry no plan has seen.
Params resolvePluginParams(const Registry& registry, PluginKind kind, const PluginUse& use);
// Resolves every plugin entry of `m` once (PluginUse::resolved), before
// anything is written or computed: an unknown defence of descriptor 1 failed
// only after descriptor 0's units ran, leaving plan.json behind.
void resolvePluginUses(const Registry& registry, Manifest& m);

// Plugin `use` built as `Interface` (whose kPluginKind says where to look).
template <typename Interface>
std::unique_ptr<Interface> build(const Registry& registry, const PluginUse& use, const Params& params) {
  try {
    return registry.create<Interface>(use.plugin, params);
  } catch (const Error& e) {
    fail("{}: {}", use.where, e.what());
  }
}

template <typename Interface>
std::unique_ptr<Interface> build(const Registry& registry, const PluginUse& use) {
  return build<Interface>(registry, use, resolvePluginParams(registry, Interface::kPluginKind, use));
}

}  // namespace advpr
