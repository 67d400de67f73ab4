// Contract checks every plugin of a kind must pass. Each returns the list of
// violations (empty = conforms), so a test can also show that a deliberately
// broken plugin is caught.
#pragma once
#include <advpr/registry.hpp>

#include <optional>
#include <string>
#include <vector>

namespace conformance {
using Violations = std::vector<std::string>;
Violations checkParameters(const advpr::LoadedPlugin& plugin);
Violations checkAttack(const advpr::LoadedPlugin& plugin);
Violations checkDetector(const advpr::LoadedPlugin& plugin);
Violations checkNavigator(const advpr::LoadedPlugin& plugin);
Violations checkDescriptor(const advpr::LoadedPlugin& plugin);
Violations checkPlugin(const advpr::LoadedPlugin& plugin);  // parameters + the kind's contract
// Why the plugin cannot be checked here (its example file is absent), or nothing.
std::optional<std::string> missingExampleFile(const advpr::LoadedPlugin& plugin);
}  // namespace conformance
