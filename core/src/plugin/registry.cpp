#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/hash.hpp>

#include "plugin/elf_check.hpp"
#include "plugin/load_probe.hpp"
#include "plugin/plugin_index.hpp"
#include "plugin/registry.hpp"

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <optional>
#include <iostream>
#include <set>
#include <sstream>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <functional>

namespace advpr {

namespace fs = std::filesystem;

struct Registry::Libraries {
  std::vector<boost::dll::shared_library> handles;
  std::set<fs::path> loaded;  // canonical paths, so a directory listed twice is harmless
  std::set<fs::path> known;   // loaded or deferred
  // Plugins of libraries not loaded yet, from the plugin index: name -> library.
  std::map<std::pair<PluginKind, std::string>, fs::path> deferred;
  // Script loaders found on the plugin path: extension (".py") -> library
  // (libadvpr_script_loader_py.so), loaded when a script of theirs is.
  std::map<std::string, fs::path> script_loaders;
  std::map<std::string, boost::dll::shared_library> loader_handles;
  std::vector<fs::path> unloadable_scripts;  // scripts no loader on the path reads (for messages)
  std::vector<std::string> left_out;         // "library: why", libraries that crashed when first read
};

Registry::Registry() : libraries_(std::make_unique<Libraries>()) {}

// Plugins' code lives in the libraries: drop the infos (and their std::function
// targets) before unloading.
Registry::~Registry() {
  plugins_.clear();
  libraries_.reset();
}

const char* toString(PluginKind kind) { return enumName(kind); }

namespace {
class CollectingRegistrar : public PluginRegistrar {
 public:
  void add(PluginInfo info) override { infos.push_back(std::move(info)); }
  std::vector<PluginInfo> infos;
};
}  // namespace

namespace {

[[noreturn]] void nameTaken(PluginKind kind, const std::string& name, const fs::path& a, const fs::path& b) {
  fail("two plugins claim the {} name '{}': {} and {}; remove one library from the plugin "
       "path or rename the plugin",
       toString(kind), name, a.string(), b.string());
}

}  // namespace

void Registry::ensureNameFree(const PluginInfo& info, const fs::path& origin) const {
  auto it = plugins_.find({info.kind, info.name});
  if (it != plugins_.end()) nameTaken(info.kind, info.name, it->second.library, origin);
  auto d = libraries_->deferred.find({info.kind, info.name});
  if (d != libraries_->deferred.end() && d->second != origin) nameTaken(info.kind, info.name, d->second, origin);
}

void Registry::add(PluginInfo info, const fs::path& origin) {
  if (info.name.empty() || !info.create)
    fail("{}: a plugin registered without a name or factory; fill PluginInfo::name and ::create",
         origin.string());
  ensureNameFree(info, origin);
  auto key = std::make_pair(info.kind, info.name);
  plugins_.emplace(key, LoadedPlugin{std::move(info), origin});
}

void Registry::loadLibrary(const fs::path& library) {
  std::error_code ec;
  const fs::path canonical = fs::canonical(library, ec);
  if (ec) fail("plugin library '{}' does not exist", library.string());
  if (libraries_->loaded.count(canonical)) return;
  if (isScript(canonical)) return loadScript(canonical);

  checkElfFile(canonical);  // before dlopen: mapping a truncated file can crash the loader
  const auto stage = [&](const char* what) {
    if (stage_) stage_(what);
  };
  boost::dll::shared_library lib;
  boost::system::error_code load_error;
  stage("its static constructors (while the loader mapped it)");
  try {
    lib.load(canonical.string(), load_error, boost::dll::load_mode::rtld_lazy);
  } catch (const std::exception& e) {  // a static constructor threw through the loader
    throw PluginCodeThrew(fmt::format("plugin library '{}' threw from its static constructors while it loaded: {}; "
                                      "fix it or remove it from the plugin path", canonical.string(), e.what()),
                          e.what());
  }
  if (load_error)
    fail("cannot load plugin library '{}': {}. It may be truncated, not a shared library, or built for another "
         "platform: rebuild it against this advpr, or remove it from the plugin path",
         canonical.string(), load_error.message());
  if (!lib.has(ADVPR_PLUGIN_SYMBOL_ABI) || !lib.has(ADVPR_PLUGIN_SYMBOL_REGISTER))
    fail("'{}' is not an advpr plugin: it exports no {}()/{}(); define them with "
         "ADVPR_EXPORT_PLUGINS (see docs/writing-a-plugin.md)",
         canonical.string(), ADVPR_PLUGIN_SYMBOL_ABI, ADVPR_PLUGIN_SYMBOL_REGISTER);
  stage(ADVPR_PLUGIN_SYMBOL_ABI "()");
  const int abi = lib.get<int()>(ADVPR_PLUGIN_SYMBOL_ABI)();
  if (abi != kAbiVersion)
    fail("plugin '{}' was built for advpr ABI version {}, this advpr has ABI version {}; rebuild "
         "the plugin against the installed advpr",
         canonical.string(), abi, kAbiVersion);

  stage(ADVPR_PLUGIN_SYMBOL_REGISTER "()");
  auto& registerPlugins = lib.get<void(PluginRegistrar&)>(ADVPR_PLUGIN_SYMBOL_REGISTER);
  admit(canonical, "plugin library", [&](PluginRegistrar& registrar) { registerPlugins(registrar); });
  libraries_->handles.push_back(std::move(lib));
}

// What a library's or script's registration adds: every name checked before
// any is added, so a failed load leaves no half state.
void Registry::admit(const fs::path& canonical, const char* what,
                     const std::function<void(PluginRegistrar&)>& registration) {
  CollectingRegistrar registrar;
  // Registration runs the plugin's code: whatever it throws names the file.
  try {
    registration(registrar);
  } catch (const Error& e) {
    fail("{} '{}' failed while registering its plugins: {}", what, canonical.string(), e.what());
  } catch (const std::exception& e) {
    fail("{} '{}' threw while registering its plugins: {}", what, canonical.string(), e.what());
  } catch (...) {
    fail("{} '{}' threw something that is not an exception (e.g. an int) while registering its plugins; "
         "fix its ADVPR_EXPORT_PLUGINS block", what, canonical.string());
  }
  if (registrar.infos.empty()) fail("{} '{}' registered no plugins", what, canonical.string());
  // Every entry checked before any is added: an entry added before a later one failed kept a factory
  // whose code the failed load then unmapped (the registry's destructor segfaulted).
  std::set<std::pair<PluginKind, std::string>> seen;
  for (const auto& info : registrar.infos) {
    if (info.name.empty() || !info.create)
      fail("{} '{}': a plugin registered without a name or factory; fill PluginInfo::name and ::create", what,
           canonical.string());
    for (const auto& spec : info.params)  // a default outside its own range or choices was used as given
      if (const auto problem = checkParam(spec, spec.default_value))
        fail("{} '{}': {} '{}' declares a default its own spec refuses ({}); make the default one of its values",
             what, canonical.string(), toString(info.kind), info.name, *problem);
    if (!seen.emplace(info.kind, info.name).second)
      fail("{} '{}' registers the {} name '{}' twice; give each plugin its own name", what, canonical.string(),
           toString(info.kind), info.name);
    ensureNameFree(info, canonical);
  }
  for (auto it = libraries_->deferred.begin(); it != libraries_->deferred.end();)
    it = it->second == canonical ? libraries_->deferred.erase(it) : std::next(it);
  writeIndex(canonical, registrar.infos);
  libraries_->loaded.insert(canonical);
  libraries_->known.insert(canonical);
  for (auto& info : registrar.infos) add(std::move(info), canonical);
}

// A plugin written in a scripting language: the loader library for its
// extension (libadvpr_script_loader_<ext>.so on the plugin path) reads it.
// The loader exports the ABI symbol and
//   void advpr_load_script(const char* path, advpr::PluginRegistrar&).
void Registry::loadScript(const fs::path& canonical) {
  const std::string ext = canonical.extension().string();
  auto found = libraries_->script_loaders.find(ext);
  if (found == libraries_->script_loaders.end())
    fail("cannot load plugin script '{}': no loader for '{}' files is on the plugin path (libadvpr_script_loader_{}.so); "
         "build advpr with its {} support (docs/python.md), or remove the file from the plugin path",
         canonical.string(), ext, ext.substr(1), ext.substr(1));
  auto handle = libraries_->loader_handles.find(ext);
  if (handle == libraries_->loader_handles.end()) {
    checkElfFile(found->second);
    boost::dll::shared_library lib;
    boost::system::error_code load_error;
    lib.load(found->second.string(), load_error, boost::dll::load_mode::rtld_lazy | boost::dll::load_mode::rtld_global);
    if (load_error)
      fail("cannot load the script loader '{}': {}; rebuild advpr", found->second.string(), load_error.message());
    if (!lib.has(ADVPR_PLUGIN_SYMBOL_ABI) || !lib.has(ADVPR_SCRIPT_SYMBOL_LOAD))
      fail("'{}' is not an advpr script loader: it exports no {}()/{}()", found->second.string(),
           ADVPR_PLUGIN_SYMBOL_ABI, ADVPR_SCRIPT_SYMBOL_LOAD);
    const int abi = lib.get<int()>(ADVPR_PLUGIN_SYMBOL_ABI)();
    if (abi != kAbiVersion)
      fail("script loader '{}' was built for advpr ABI version {}, this advpr has ABI version {}; rebuild it",
           found->second.string(), abi, kAbiVersion);
    handle = libraries_->loader_handles.emplace(ext, std::move(lib)).first;
  }
  auto& loadFile = handle->second.get<void(const char*, PluginRegistrar&)>(ADVPR_SCRIPT_SYMBOL_LOAD);
  const std::string path = canonical.string();
  admit(canonical, "plugin script", [&](PluginRegistrar& registrar) { loadFile(path.c_str(), registrar); });
}

void Registry::deferOrLoad(const fs::path& library) {
  if (!deferIndexed(library)) loadLibrary(library);
}

// Defers a library the index knows (true; also for one known already); false
// when it has no index entry, without loading it.
bool Registry::deferIndexed(const fs::path& library) {
  std::error_code ec;
  const fs::path canonical = fs::canonical(library, ec);
  if (ec) fail("plugin library '{}' does not exist", library.string());
  if (libraries_->known.count(canonical)) return true;
  const auto names = readIndex(canonical);
  if (!names) return false;
  for (const auto& [kind, name] : *names) {
    auto it = plugins_.find({kind, name});
    if (it != plugins_.end()) nameTaken(kind, name, it->second.library, canonical);
    auto d = libraries_->deferred.find({kind, name});
    if (d != libraries_->deferred.end()) nameTaken(kind, name, d->second, canonical);
  }
  for (const auto& key : *names) libraries_->deferred.emplace(key, canonical);
  libraries_->known.insert(canonical);
  return true;
}

// Libraries the index does not know (canonical paths) are first read in
// child processes (plugin/load_probe.hpp): each that crashes there is left
// out and named; the others the children indexed, so deferOrLoad defers them.
void Registry::probeNew(const std::vector<fs::path>& fresh) {
  if (fresh.empty()) return;
  const auto crashes = crashesWhileLoading(fresh, [](const fs::path& library, const StageMark& mark) {
    Registry probe;
    probe.stage_ = mark;
    probe.loadLibrary(library);
    mark("its static destructors (while it was unloaded)");
  });
  for (std::size_t i = 0; i < fresh.size(); ++i) {
    if (crashes[i].empty()) continue;
    libraries_->left_out.push_back(fmt::format("{}: {}", fresh[i].string(), crashes[i]));
    libraries_->known.insert(fresh[i]);
    std::cerr << fmt::format("advpr: warning: plugin library {} {}; it is left out of the plugins -- fix it or "
                             "remove it from the plugin path\n",
                             fresh[i].string(), crashes[i]);
  }
}

void Registry::loadAllDeferred() const {
  while (!libraries_->deferred.empty()) {
    const fs::path library = libraries_->deferred.begin()->second;  // a copy: loading erases the entry
    const_cast<Registry*>(this)->loadLibrary(library);
  }
}

std::size_t Registry::loadedLibraries() const { return libraries_->loaded.size(); }

std::string Registry::leftOutNote() const {
  if (libraries_->left_out.empty()) return "";
  return fmt::format("; left out of the plugins, it may be in one of these: {}", fmt::join(libraries_->left_out, "; "));
}

void Registry::loadDirectory(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  std::vector<fs::path> libs, scripts;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const auto name = entry.path().filename().string();
    if (!entry.is_regular_file()) continue;
    if (name.rfind(kScriptLoaderPrefix, 0) == 0 && entry.path().extension() == ".so") {
      const std::string ext = "." + entry.path().stem().string().substr(std::strlen(kScriptLoaderPrefix));
      libraries_->script_loaders.emplace(ext, fs::canonical(entry.path()));  // the first one found wins
    } else if (name.rfind("lib", 0) == 0 && entry.path().extension() == ".so") {
      libs.push_back(entry.path());
    } else if (isScriptName(name)) {
      scripts.push_back(entry.path());
    }
  }
  std::sort(libs.begin(), libs.end());  // deterministic order, deterministic errors
  std::sort(scripts.begin(), scripts.end());
  std::vector<fs::path> fresh;  // the index's libraries are deferred at once, each index entry read once
  for (const auto& lib : libs)
    if (!deferIndexed(lib)) fresh.push_back(fs::canonical(lib));
  probeNew(fresh);
  for (const auto& lib : fresh) deferOrLoad(lib);
  for (const auto& script : scripts) {
    if (libraries_->script_loaders.count(script.extension().string()))
      deferOrLoad(script);
    else
      libraries_->unloadable_scripts.push_back(script);
  }
}

// Python plugin files (my_detector.py); names starting with '_' or '.' are
// helpers a plugin imports (_common.py, __init__.py), not plugins.
bool Registry::isScriptName(const std::string& name) {
  return name.size() > 3 && name.compare(name.size() - 3, 3, ".py") == 0 && name[0] != '_' && name[0] != '.';
}
bool Registry::isScript(const fs::path& file) { return file.extension() == ".py"; }

fs::path executableDir() { return fs::path(boost::dll::program_location().parent_path().string()); }

// <prefix> of this libadvpr_core (<prefix>/lib/libadvpr_core.so): where the
// kernel finds its plugins and tools when the program is not advpr's own
// (python3 importing advpr).
fs::path kernelPrefix() {
  // Canonical first: the loader may have found the library as <module>/../../../libadvpr_core.so.0.
  std::error_code ec;
  const fs::path library = fs::weakly_canonical(fs::path(boost::dll::this_line_location().string()), ec);
  return library.parent_path().parent_path();
}

fs::path installedFile(const fs::path& relative) {
  const fs::path beside_program = (executableDir() / ".." / relative).lexically_normal();
  std::error_code ec;
  if (fs::exists(beside_program, ec)) return beside_program;
  return (kernelPrefix() / relative).lexically_normal();
}

void Registry::loadDefault(const std::vector<fs::path>& extra) {
  loadDirectory(installedFile(fs::path("lib") / "advpr" / "plugins"));
  if (const char* env = std::getenv("ADVPR_PLUGIN_PATH")) {
    std::stringstream stream(env);
    std::string dir;
    while (std::getline(stream, dir, ':'))
      if (!dir.empty()) loadDirectory(dir);
  }
  for (const auto& dir : extra) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      fail("plugin directory '{}' (from the manifest's plugin_path) does not exist", dir.string());
    loadDirectory(dir);
  }
}

const LoadedPlugin* Registry::find(PluginKind kind, const std::string& name) const {
  auto it = plugins_.find({kind, name});
  if (it != plugins_.end()) return &it->second;
  auto d = libraries_->deferred.find({kind, name});
  if (d == libraries_->deferred.end()) return nullptr;
  const fs::path library = d->second;  // a copy: loading erases the entry
  const_cast<Registry*>(this)->loadLibrary(library);
  it = plugins_.find({kind, name});
  return it == plugins_.end() ? nullptr : &it->second;
}

std::vector<const LoadedPlugin*> Registry::list(PluginKind kind) const {
  loadAllDeferred();
  std::vector<const LoadedPlugin*> out;
  for (const auto& [key, plugin] : plugins_)
    if (key.first == kind) out.push_back(&plugin);
  return out;
}

std::vector<const LoadedPlugin*> Registry::all() const {
  loadAllDeferred();
  std::vector<const LoadedPlugin*> out;
  for (const auto& [key, plugin] : plugins_) out.push_back(&plugin);
  return out;
}

std::vector<const LoadedPlugin*> Registry::from(const fs::path& library) const {
  std::vector<const LoadedPlugin*> out;
  for (const auto& [key, plugin] : plugins_)
    if (plugin.library == library) out.push_back(&plugin);
  return out;
}

std::unique_ptr<PluginBase> Registry::createBase(PluginKind kind, const std::string& name,
                                                 const Params& params) const {
  const LoadedPlugin* plugin = find(kind, name);
  if (!plugin) {
    std::vector<std::string> known;
    for (const auto* p : list(kind)) known.push_back(p->info.name);
    std::string scripts;
    if (!libraries_->unloadable_scripts.empty())
      scripts = fmt::format("; {} plugin script(s) on the plugin path were not read, since this advpr has no loader "
                            "for them (e.g. {}: build it with Python support, docs/python.md)",
                            libraries_->unloadable_scripts.size(), libraries_->unloadable_scripts.front().string());
    fail("no {} plugin named '{}' is loaded (known: {}); check the name, or add its directory "
         "to ADVPR_PLUGIN_PATH{}{}",
         toString(kind), name, known.empty() ? "none" : fmt::format("{}", fmt::join(known, ", ")), scripts,
         leftOutNote());
  }
  return plugin->info.create(params);
}

}  // namespace advpr
