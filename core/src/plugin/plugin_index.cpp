#include "plugin/plugin_index.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/hash.hpp>

#include <cstdlib>
#include <fstream>

namespace advpr {

namespace fs = std::filesystem;

// The plugin index: for each library seen, the names it registers, valid
// while its path, size, modification time and this advpr's ABI are the same.
static fs::path indexDir() {
  if (const char* dir = std::getenv("ADVPR_PLUGIN_INDEX")) return dir;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return fs::path(xdg) / "advpr" / "plugin-index";
  const char* home = std::getenv("HOME");
  return fs::path(home ? home : ".") / ".cache" / "advpr" / "plugin-index";
}

static std::string indexStamp(const fs::path& library) {
  std::error_code ec;
  const auto size = fs::file_size(library, ec);
  const auto time = fs::last_write_time(library, ec).time_since_epoch().count();
  return fmt::format("advpr-plugin-index/1 abi={} size={} mtime={}", kAbiVersion, size, time);
}

static fs::path indexFile(const fs::path& library) { return indexDir() / (Hasher().add(library.string()).hex() + ".txt"); }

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

}  // namespace advpr
