// A plugin named by a manifest entry (PluginUse), resolved against the
// plugins loaded in a Registry: its parameters validated and typed, path
// parameters made absolute. Errors name the manifest location.
#pragma once
#include <advpr/manifest.hpp>
#include <advpr/params.hpp>
#include <advpr/registry.hpp>

namespace advpr {

// Validated parameters of one plugin use (errors name the manifest location and the known plugins).
Params resolvePluginParams(const Registry& registry, PluginKind kind, const PluginUse& use);

}  // namespace advpr
