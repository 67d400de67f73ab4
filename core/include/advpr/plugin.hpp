// The kernel/plugin boundary. A plugin is a shared library that exports two C
// symbols: advpr_plugin_abi_version() and advpr_register_plugins(). The latter
// adds one PluginInfo per component it provides. Use ADVPR_EXPORT_PLUGINS to
// define both.
#pragma once
#include <advpr/enum_names.hpp>
#include <advpr/params.hpp>
#include <advpr/version.hpp>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace advpr {

enum class PluginKind { Descriptor, Attack, Detector, Navigator, Defence, Matcher };
inline constexpr PluginKind kLastPluginKind = PluginKind::Matcher;
const char* toString(PluginKind kind);

class PluginBase {
 public:
  virtual ~PluginBase() = default;
};

struct PluginInfo {
  PluginKind kind = PluginKind::Attack;
  std::string name;     // unique across all loaded plugins, used in manifests
  std::string summary;  // one line for `advpr plugins`
  std::vector<ParamSpec> params;
  // Builds an instance from validated parameters; may throw advpr::Error for
  // constraints across parameters (ART-style: checked on construction).
  std::function<std::unique_ptr<PluginBase>(const Params&)> create;
  // Parameters that make a working instance when the defaults cannot (a
  // required model file, say); path values may use ${VAR:-default}. Used by
  // the conformance suite, which skips the plugin when a file is missing.
  std::map<std::string, ParamValue> example;
};

// Ownership moves to the result when `*from` is a Derived; otherwise the
// result is empty and `from` keeps the object. The one place plugins are
// down-cast (registry, conformance suite, image descriptors).
template <typename Derived, typename Base>
std::unique_ptr<Derived> takeAs(std::unique_ptr<Base>& from) {
  auto* typed = dynamic_cast<Derived*>(from.get());
  if (!typed) return nullptr;
  from.release();
  return std::unique_ptr<Derived>(typed);
}

// The common case: one concrete class constructed from Params. Its kind comes
// from the interface it implements (each declares `kPluginKind`), as in ROS
// class_loader: a detector cannot be registered as an attack by a typo.
template <typename Concrete>
PluginInfo pluginInfo(std::string name, std::string summary, std::vector<ParamSpec> params) {
  static_assert(std::is_base_of_v<PluginBase, Concrete>, "a plugin implements an advpr interface");
  PluginInfo info;
  info.kind = Concrete::kPluginKind;
  info.name = std::move(name);
  info.summary = std::move(summary);
  info.params = std::move(params);
  info.create = [](const Params& p) -> std::unique_ptr<PluginBase> {
    return std::make_unique<Concrete>(p);
  };
  return info;
}

class PluginRegistrar {
 public:
  virtual ~PluginRegistrar() = default;
  virtual void add(PluginInfo info) = 0;
  // registrar.add<MyDetector>("name", "summary", {params...})
  template <typename Concrete>
  void add(std::string name, std::string summary, std::vector<ParamSpec> params) {
    add(pluginInfo<Concrete>(std::move(name), std::move(summary), std::move(params)));
  }
};

// The same with the kind written out (plugins written before pluginInfo); a
// kind that is not the interface's fails when the registry loads the library.
template <typename Concrete>
PluginInfo makePluginInfo(PluginKind kind, std::string name, std::string summary,
                          std::vector<ParamSpec> params) {
  PluginInfo info = pluginInfo<Concrete>(std::move(name), std::move(summary), std::move(params));
  info.kind = kind;
  return info;
}

}  // namespace advpr

ADVPR_ENUM_NAMES(PluginKind, {PluginKind::Descriptor, "descriptor"}, {PluginKind::Attack, "attack"},
                 {PluginKind::Detector, "detector"}, {PluginKind::Navigator, "navigator"},
                 {PluginKind::Defence, "defence"}, {PluginKind::Matcher, "matcher"});

#define ADVPR_PLUGIN_SYMBOL_ABI "advpr_plugin_abi_version"
#define ADVPR_PLUGIN_SYMBOL_REGISTER "advpr_register_plugins"
// A script loader (libadvpr_script_loader_<ext>.so) reads plugin scripts of
// one extension: it exports the ABI symbol and
//   extern "C" void advpr_load_script(const char* path, advpr::PluginRegistrar&);
#define ADVPR_SCRIPT_SYMBOL_LOAD "advpr_load_script"
namespace advpr {
inline constexpr const char* kScriptLoaderPrefix = "libadvpr_script_loader_";
}

// Defines the two exported entry points. The body receives `registrar`.
#define ADVPR_EXPORT_PLUGINS(registrar)                                                  \
  extern "C" __attribute__((visibility("default"))) int advpr_plugin_abi_version() {     \
    return ::advpr::kAbiVersion;                                                          \
  }                                                                                       \
  extern "C" __attribute__((visibility("default"))) void advpr_register_plugins(         \
      ::advpr::PluginRegistrar& registrar)
