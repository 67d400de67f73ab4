// The registry: every plugin the kernel knows, loaded from shared libraries
// at run time with Boost.DLL. Nothing in core links a plugin.
#pragma once
#include <advpr/error.hpp>
#include <advpr/plugin.hpp>

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace advpr {

struct LoadedPlugin {
  PluginInfo info;
  std::filesystem::path library;  // where it was loaded from
};

class Registry {
 public:
  Registry();
  ~Registry();
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  // Loads one plugin library, or one plugin script (a .py file, read by the
  // script loader for its extension found on the plugin path: docs/python.md).
  // Throws advpr::Error when the file is not an advpr plugin, was built for
  // another ABI, or claims a name already taken.
  void loadLibrary(const std::filesystem::path& library);
  // Finds every lib*.so and plugin script (*.py not starting with '_') in
  // `dir` (not recursive); a missing dir is skipped.
  // A library seen before (same path, size, mtime and ABI: its names are in
  // the plugin index, $ADVPR_PLUGIN_INDEX or ~/.cache/advpr/plugin-index) is
  // loaded only when one of its plugins is asked for, so a run does not pay
  // for libraries it does not use (LibTorch's dlopen alone is ~0.7 s).
  void loadDirectory(const std::filesystem::path& dir);
  // Loads the default search path: <prefix>/lib/advpr/plugins (installedFile), then every
  // directory of $ADVPR_PLUGIN_PATH (':'-separated), then `extra`.
  void loadDefault(const std::vector<std::filesystem::path>& extra = {});
  // Adds a plugin compiled into the caller (tests).
  void add(PluginInfo info, const std::filesystem::path& origin = "<built-in>");

  // These load deferred libraries as needed (logically const: what the
  // registry knows does not change, only whether the code is mapped yet).
  // Loading is not thread-safe: the kernel finds every plugin a run uses
  // while planning (its inputs hash reads their libraries), before any
  // parallel stage builds instances.
  const LoadedPlugin* find(PluginKind kind, const std::string& name) const;
  std::vector<const LoadedPlugin*> list(PluginKind kind) const;
  std::vector<const LoadedPlugin*> all() const;
  // The plugins loaded from one library or script (canonical path); loads nothing.
  std::vector<const LoadedPlugin*> from(const std::filesystem::path& library) const;
  // How many plugin libraries are loaded into the process (not deferred).
  std::size_t loadedLibraries() const;
  // The libraries left out because they crashed when first read
  // (plugin/load_probe.hpp), for the messages that cannot find a plugin: "" when none.
  std::string leftOutNote() const;

  // Builds plugin `name` as `Interface`, from validated params; the kind is
  // the one the interface declares (Interface::kPluginKind), as ROS
  // class_loader takes the base class for the kind.
  template <typename Interface>
  std::unique_ptr<Interface> create(const std::string& name, const Params& params) const {
    constexpr PluginKind kind = Interface::kPluginKind;
    auto base = createBase(kind, name, params);
    auto typed = takeAs<Interface>(base);
    if (!typed) fail("plugin '{}' does not implement the {} interface", name, toString(kind));
    return typed;
  }

 private:
  std::unique_ptr<PluginBase> createBase(PluginKind kind, const std::string& name,
                                         const Params& params) const;
  void ensureNameFree(const PluginInfo& info, const std::filesystem::path& origin) const;
  void admit(const std::filesystem::path& canonical, const char* what,
             const std::function<void(PluginRegistrar&)>& registration);
  void loadScript(const std::filesystem::path& canonical);
  static bool isScriptName(const std::string& file_name);
  static bool isScript(const std::filesystem::path& file);
  void deferOrLoad(const std::filesystem::path& library);
  bool deferIndexed(const std::filesystem::path& library);
  void probeNew(const std::vector<std::filesystem::path>& fresh);
  // Called at each stage of loadLibrary (the load probe's child records where it died).
  std::function<void(const char*)> stage_;
  void loadAllDeferred() const;
  struct Libraries;
  std::unique_ptr<Libraries> libraries_;  // kept loaded for the registry's lifetime
  mutable std::map<std::pair<PluginKind, std::string>, LoadedPlugin> plugins_;
};

// Directory of the running executable (for locating plugins and tools).
std::filesystem::path executableDir();
// An installed file, `relative` to the prefix (lib/advpr/plugins,
// share/advpr/tools/report.py): beside the advpr program when it runs, else
// beside the libadvpr_core in use (advpr imported from Python).
std::filesystem::path installedFile(const std::filesystem::path& relative);

}  // namespace advpr
