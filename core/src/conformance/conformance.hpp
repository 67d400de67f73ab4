// Contract checks every plugin of a kind must pass. Each returns the list of
// violations (empty = conforms), so a test can also show that a deliberately
// broken plugin is caught. Installed with the kernel: `advpr check-plugin
// LIB.so` runs them on a third party's library, and out-of-tree test suites
// can call them.
#pragma once
#include <advpr/features.hpp>

#include "plugin/registry.hpp"

#include <opencv2/core/mat.hpp>

#include <cstdint>

#include <optional>
#include <string>
#include <vector>

namespace advpr::conformance {
using Violations = std::vector<std::string>;
// Deterministic random inputs: rows x cols uniform in [-1, 1); an 8-bit BGR image.
FeatureMatrix randomMatrix(int rows, int cols, std::uint64_t seed);
cv::Mat randomImage(int rows, int cols, std::uint64_t seed);
Violations checkParameters(const advpr::LoadedPlugin& plugin);
Violations checkAttack(const advpr::LoadedPlugin& plugin);
Violations checkDetector(const advpr::LoadedPlugin& plugin);
Violations checkNavigator(const advpr::LoadedPlugin& plugin);
Violations checkDescriptor(const advpr::LoadedPlugin& plugin);
Violations checkDefence(const advpr::LoadedPlugin& plugin);
Violations checkMatcher(const advpr::LoadedPlugin& plugin);
Violations checkPlugin(const advpr::LoadedPlugin& plugin);  // parameters + the kind's contract
// Why the plugin cannot be checked here (its example file is absent), or nothing.
std::optional<std::string> missingExampleFile(const advpr::LoadedPlugin& plugin);
}  // namespace advpr::conformance
