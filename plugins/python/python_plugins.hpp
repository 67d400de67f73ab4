// Internal to the Python script loader: the adapters from a Python plugin
// instance to each advpr interface (one file each).
#pragma once
#include "python_call.hpp"

#include <memory>

namespace advpr::python {

std::unique_ptr<PluginBase> makeDetector(PythonInstance instance);
std::unique_ptr<PluginBase> makeAttack(PythonInstance instance);
std::unique_ptr<PluginBase> makeDefence(PythonInstance instance);
std::unique_ptr<PluginBase> makeMatcher(PythonInstance instance);
std::unique_ptr<PluginBase> makeNavigator(PythonInstance instance);

}  // namespace advpr::python
