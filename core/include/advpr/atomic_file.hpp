// Results are written to a temporary file in the target's directory and
// renamed over it, so a reader (or an interrupted run) never sees half a file.
#pragma once
#include <cstddef>
#include <filesystem>
#include <string>

namespace advpr {
void writeFileAtomic(const std::filesystem::path& path, const std::string& content);
// Creates `dir` (and parents); a clear error naming `what` when it is a file or cannot be made.
void ensureDirectory(const std::filesystem::path& dir, const std::string& what);
// The whole of `path`. A regular file is read at the size it reports; a
// source that reports none (a pipe, /proc) in chunks, up to kUnsizedReadLimit.
inline constexpr std::size_t kUnsizedReadLimit = std::size_t{256} << 20;
std::string readFile(const std::filesystem::path& path);
// `text` without a leading UTF-8 byte-order mark (spreadsheets write one).
std::string withoutBom(std::string text);
}  // namespace advpr
