#include <advpr/error.hpp>
#include <advpr/atomic_file.hpp>
#include <advpr/hash.hpp>
#include <advpr/registry.hpp>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <elf.h>

#include <cstring>
#include <fstream>

namespace advpr {

namespace fs = std::filesystem;

struct Registry::Libraries {
  std::vector<boost::dll::shared_library> handles;
  std::set<fs::path> loaded;  // canonical paths, so a directory listed twice is harmless
  std::set<fs::path> known;   // loaded or deferred
  // Plugins of libraries not loaded yet, from the plugin index: name -> library.
  std::map<std::pair<PluginKind, std::string>, fs::path> deferred;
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

// The plugin index: for each library seen, the names it registers, valid
// while its path, size, modification time and this advpr's ABI are the same.
fs::path indexDir() {
  if (const char* dir = std::getenv("ADVPR_PLUGIN_INDEX")) return dir;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return fs::path(xdg) / "advpr" / "plugin-index";
  const char* home = std::getenv("HOME");
  return fs::path(home ? home : ".") / ".cache" / "advpr" / "plugin-index";
}

std::string indexStamp(const fs::path& library) {
  std::error_code ec;
  const auto size = fs::file_size(library, ec);
  const auto time = fs::last_write_time(library, ec).time_since_epoch().count();
  return fmt::format("advpr-plugin-index/1 abi={} size={} mtime={}", kAbiVersion, size, time);
}

fs::path indexFile(const fs::path& library) { return indexDir() / (Hasher().add(library.string()).hex() + ".txt"); }

using Names = std::vector<std::pair<PluginKind, std::string>>;

std::optional<Names> readIndex(const fs::path& library) {
  std::ifstream in(indexFile(library));
  std::string stamp, path;
  if (!std::getline(in, stamp) || stamp != indexStamp(library)) return std::nullopt;
  if (!std::getline(in, path) || path != library.string()) return std::nullopt;
  Names names;
  int kind;
  std::string name;
  while (in >> kind >> name) {
    if (kind < 0 || kind > static_cast<int>(kLastPluginKind)) return std::nullopt;
    names.emplace_back(static_cast<PluginKind>(kind), name);
  }
  if (names.empty()) return std::nullopt;
  return names;
}

// Best effort: without a writable cache the library is simply loaded every time.
void writeIndex(const fs::path& library, const std::vector<PluginInfo>& infos) {
  std::string text = indexStamp(library) + "\n" + library.string() + "\n";
  for (const auto& info : infos) {
    if (info.name.find_first_of(" \t\n") != std::string::npos) return;  // not representable: never deferred
    text += fmt::format("{} {}\n", static_cast<int>(info.kind), info.name);
  }
  try {
    std::error_code ec;
    fs::create_directories(indexDir(), ec);
    writeFileAtomic(indexFile(library), text);
  } catch (const Error&) {
  }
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

namespace {
// A shared library's ELF header and the tables it points to must lie inside
// the file; otherwise the dynamic loader maps past its end (SIGBUS) or fails
// with an errno that says nothing ("Bad file descriptor").
void checkElfFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  Elf64_Ehdr header{};
  in.read(reinterpret_cast<char*>(&header), sizeof header);
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  auto bad = [&](const char* why) {
    fail("cannot load plugin library '{}': {} -- the file is truncated or not a shared library; rebuild it against "
         "this advpr, or remove it from the plugin path",
         path.string(), why);
  };
  if (!in || ec || std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0) bad("it has no ELF header");
  if (header.e_ident[EI_CLASS] != ELFCLASS64 || header.e_type != ET_DYN) bad("it is not a 64-bit shared object");
  const auto end = [&](std::uint64_t offset, std::uint64_t count, std::uint64_t entry) {
    return offset + count * entry;
  };
  if (end(header.e_phoff, header.e_phnum, header.e_phentsize) > size ||
      end(header.e_shoff, header.e_shnum, header.e_shentsize) > size)
    bad("its program or section headers lie past the end of the file");
  for (int i = 0; i < header.e_phnum; ++i) {
    Elf64_Phdr ph{};
    in.seekg(static_cast<std::streamoff>(header.e_phoff + static_cast<std::uint64_t>(i) * header.e_phentsize));
    in.read(reinterpret_cast<char*>(&ph), sizeof ph);
    if (!in || ph.p_offset + ph.p_filesz > size) bad("a segment lies past the end of the file");
  }
}
}  // namespace

void Registry::loadLibrary(const fs::path& library) {
  std::error_code ec;
  const fs::path canonical = fs::canonical(library, ec);
  if (ec) fail("plugin library '{}' does not exist", library.string());
  if (libraries_->loaded.count(canonical)) return;

  checkElfFile(canonical);  // before dlopen: mapping a truncated file can crash the loader
  boost::dll::shared_library lib;
  boost::system::error_code load_error;
  lib.load(canonical.string(), load_error, boost::dll::load_mode::rtld_lazy);
  if (load_error)
    fail("cannot load plugin library '{}': {}. It may be truncated, not a shared library, or built for another "
         "platform: rebuild it against this advpr, or remove it from the plugin path",
         canonical.string(), load_error.message());
  if (!lib.has(ADVPR_PLUGIN_SYMBOL_ABI) || !lib.has(ADVPR_PLUGIN_SYMBOL_REGISTER))
    fail("'{}' is not an advpr plugin: it exports no {}()/{}(); define them with "
         "ADVPR_EXPORT_PLUGINS (see docs/writing-a-plugin.md)",
         canonical.string(), ADVPR_PLUGIN_SYMBOL_ABI, ADVPR_PLUGIN_SYMBOL_REGISTER);
  const int abi = lib.get<int()>(ADVPR_PLUGIN_SYMBOL_ABI)();
  if (abi != kAbiVersion)
    fail("plugin '{}' was built for advpr ABI version {}, this advpr has ABI version {}; rebuild "
         "the plugin against the installed advpr",
         canonical.string(), abi, kAbiVersion);

  CollectingRegistrar registrar;
  // A library's registration runs its code: whatever it throws names the library.
  try {
    lib.get<void(PluginRegistrar&)>(ADVPR_PLUGIN_SYMBOL_REGISTER)(registrar);
  } catch (const Error& e) {
    fail("plugin library '{}' failed while registering its plugins: {}", canonical.string(), e.what());
  } catch (const std::exception& e) {
    fail("plugin library '{}' threw while registering its plugins: {}", canonical.string(), e.what());
  } catch (...) {
    fail("plugin library '{}' threw something that is not an exception (e.g. an int) while registering its plugins; "
         "fix its ADVPR_EXPORT_PLUGINS block", canonical.string());
  }
  if (registrar.infos.empty()) fail("plugin library '{}' registered no plugins", canonical.string());
  // Check every name before adding any, so a failed load leaves no half state.
  for (const auto& info : registrar.infos) ensureNameFree(info, canonical);
  for (auto it = libraries_->deferred.begin(); it != libraries_->deferred.end();)
    it = it->second == canonical ? libraries_->deferred.erase(it) : std::next(it);
  writeIndex(canonical, registrar.infos);
  libraries_->handles.push_back(std::move(lib));
  libraries_->loaded.insert(canonical);
  libraries_->known.insert(canonical);
  for (auto& info : registrar.infos) add(std::move(info), canonical);
}

void Registry::deferOrLoad(const fs::path& library) {
  std::error_code ec;
  const fs::path canonical = fs::canonical(library, ec);
  if (ec) fail("plugin library '{}' does not exist", library.string());
  if (libraries_->known.count(canonical)) return;
  const auto names = readIndex(canonical);
  if (!names) return loadLibrary(canonical);
  for (const auto& [kind, name] : *names) {
    auto it = plugins_.find({kind, name});
    if (it != plugins_.end()) nameTaken(kind, name, it->second.library, canonical);
    auto d = libraries_->deferred.find({kind, name});
    if (d != libraries_->deferred.end()) nameTaken(kind, name, d->second, canonical);
  }
  for (const auto& key : *names) libraries_->deferred.emplace(key, canonical);
  libraries_->known.insert(canonical);
}

void Registry::loadAllDeferred() const {
  while (!libraries_->deferred.empty()) {
    const fs::path library = libraries_->deferred.begin()->second;  // a copy: loading erases the entry
    const_cast<Registry*>(this)->loadLibrary(library);
  }
}

std::size_t Registry::loadedLibraries() const { return libraries_->loaded.size(); }

void Registry::loadDirectory(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  std::vector<fs::path> libs;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const auto name = entry.path().filename().string();
    if (entry.is_regular_file() && name.rfind("lib", 0) == 0 && entry.path().extension() == ".so")
      libs.push_back(entry.path());
  }
  std::sort(libs.begin(), libs.end());  // deterministic order, deterministic errors
  for (const auto& lib : libs) deferOrLoad(lib);
}

fs::path executableDir() { return fs::path(boost::dll::program_location().parent_path().string()); }

void Registry::loadDefault(const std::vector<fs::path>& extra) {
  loadDirectory(executableDir() / ".." / "lib" / "advpr" / "plugins");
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

std::unique_ptr<PluginBase> Registry::createBase(PluginKind kind, const std::string& name,
                                                 const Params& params) const {
  const LoadedPlugin* plugin = find(kind, name);
  if (!plugin) {
    std::vector<std::string> known;
    for (const auto* p : list(kind)) known.push_back(p->info.name);
    fail("no {} plugin named '{}' is loaded (known: {}); check the name, or add its directory "
         "to ADVPR_PLUGIN_PATH",
         toString(kind), name, known.empty() ? "none" : fmt::format("{}", fmt::join(known, ", ")));
  }
  return plugin->info.create(params);
}

}  // namespace advpr
