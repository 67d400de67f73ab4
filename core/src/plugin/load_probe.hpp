// Internal to libadvpr_core: plugin libraries read for the first time are
// loaded in a child process before advpr maps them. A static constructor
// that crashes, aborts or throws, an entry point exported as data, a
// destructor that crashes at unload -- each kills the child, not advpr: the
// library is then left out, named with the signal and the stage it died in,
// and only a run that needs one of its plugins fails (Registry's "no plugin
// named" message lists it). A library that fails with an ordinary error is
// loaded again in advpr, which reports that error as before.
#pragma once
#include <advpr/error.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace advpr {

using StageMark = std::function<void(const char* stage)>;

// What loading throws when the library's own code threw through the loader
// (a static constructor): the probe leaves such a library out, as a crash.
class PluginCodeThrew : public Error {
 public:
  PluginCodeThrew(const std::string& message, std::string cause) : Error(message), cause_(std::move(cause)) {}
  const std::string& cause() const { return cause_; }  // what the library's code threw

 private:
  std::string cause_;
};
using ProbeLoad = std::function<void(const std::filesystem::path& library, const StageMark& mark)>;

// Loads the libraries one after another in a child process (a new child
// after one that died), `load` marking each stage it reaches. For each
// library, why it killed its child -- "crashed with SIGSEGV in
// advpr_register_plugins() ..." -- or "". Nothing is probed under MPI (where
// a fork is unwelcome) or where fork fails: all "".
std::vector<std::string> crashesWhileLoading(const std::vector<std::filesystem::path>& libraries, const ProbeLoad& load);

}  // namespace advpr
