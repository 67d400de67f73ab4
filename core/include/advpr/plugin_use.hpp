// A plugin named by a manifest entry (PluginUse), resolved against the
// plugins loaded in a Registry: its parameters validated and typed, path
// parameters made absolute. Errors name the manifest location.
#pragma once
#include <advpr/manifest.hpp>
#include <advpr/params.hpp>
#include <advpr/registry.hpp>

namespace advpr {

// Validated parameters of one plugin use (errors name the manifest location
// and the known plugins): the ones planning resolved (use.resolved), or
// resolved now for an entry no plan has seen.
Params resolvePluginParams(const Registry& registry, PluginKind kind, const PluginUse& use);
// Resolves every plugin entry of `m` once (PluginUse::resolved), before
// anything is written or computed: an unknown defence of descriptor 1 failed
// only after descriptor 0's units ran, leaving plan.json behind.
void resolvePluginUses(const Registry& registry, Manifest& m);

}  // namespace advpr
