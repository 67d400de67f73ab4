// Internal to libadvpr_core: the plugin index, a cache of the names each
// plugin library registers, so that a run loads only the libraries of the
// plugins it uses. Kept under $ADVPR_PLUGIN_INDEX (default
// $XDG_CACHE_HOME/advpr/plugin-index); an entry is valid while the library's
// path, size, modification time and this advpr's ABI are the same.
#pragma once
#include <advpr/plugin.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace advpr {

using Names = std::vector<std::pair<PluginKind, std::string>>;

// The names `library` registers, or nullopt when the index has no valid entry.
std::optional<Names> readIndex(const std::filesystem::path& library);
// Best effort: without a writable cache the library is simply loaded every time.
void writeIndex(const std::filesystem::path& library, const std::vector<PluginInfo>& infos);

}  // namespace advpr
