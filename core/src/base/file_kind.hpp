// Internal: what a path that is not a regular file is, in words, for the
// messages that refuse it ("a folder", "a FIFO", ...): a folder or a FIFO
// named as a manifest was reported as not existing.
#pragma once
#include <filesystem>

namespace advpr {

inline const char* notARegularFile(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::symlink_status(path, ec);
  if (ec || !fs::exists(status)) return "does not exist";
  if (fs::is_symlink(status))
    return fs::exists(path, ec) ? (fs::is_directory(path, ec) ? "is a link to a folder, not a file"
                                                              : "is a link to something that is not a regular file")
                                : "is a dangling or looping link";
  if (fs::is_directory(status)) return "is a folder, not a file";
  if (fs::is_fifo(status)) return "is a FIFO, not a regular file";
  if (fs::is_character_file(status) || fs::is_block_file(status)) return "is a device, not a regular file";
  if (fs::is_socket(status)) return "is a socket, not a regular file";
  return "is not a regular file";
}

}  // namespace advpr
