#pragma once
#include <advpr/error.hpp>
#include <advpr/navigator.hpp>

namespace advpr {
// Index of the state called `name`, or an error listing the declared states.
inline int stateIndex(const NavigatorSetup& setup, const std::string& name, const char* plugin) {
  std::string known;
  for (std::size_t i = 0; i < setup.states.size(); ++i) {
    if (setup.states[i] == name) return static_cast<int>(i);
    known += (known.empty() ? "" : ", ") + setup.states[i];
  }
  fail("navigator '{}': state '{}' is not declared in scenario.states (declared: {})", plugin, name, known);
}
}  // namespace advpr
