// Internal to libadvpr_core: the check that no plugin remembers earlier
// trials. runParadigm runs one trial twice -- before any other, and in order
// among the others -- recording every plugin output (PluginTrace), and this
// compares the two.
#pragma once
#include "loop/trial.hpp"

#include <vector>

namespace advpr {

// Fails naming the plugin, method, descriptor, trial and step of the first
// output that differs; [descriptor][method] traces of trial `trial`.
void checkNoMemory(const ParadigmInputs& in, int trial, const std::vector<std::vector<PluginTrace>>& fresh,
                   const std::vector<std::vector<PluginTrace>>& in_order);

}  // namespace advpr
