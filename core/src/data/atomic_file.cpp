#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>

#include <fstream>
#include <sstream>
#include <unistd.h>

namespace advpr {

namespace fs = std::filesystem;

void ensureDirectory(const fs::path& dir, const std::string& what) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    fail("{} '{}' exists but is a file, not a folder; remove it or choose another path", what, dir.string());
  fs::create_directories(dir, ec);
  if (ec) fail("cannot create {} '{}': {}; check the path and its permissions", what, dir.string(), ec.message());
}

void writeFileAtomic(const fs::path& path, const std::string& content) {
  if (path.has_parent_path()) ensureDirectory(path.parent_path(), "the folder of '" + path.string() + "'");
  fs::path tmp = path;
  tmp += fmt::format(".tmp{}", ::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail("cannot write '{}': check that the output directory is writable", tmp.string());
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) fail("writing '{}' failed (disk full?)", tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) fail("cannot move '{}' to '{}': {}", tmp.string(), path.string(), ec.message());
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot read '{}': the file is missing or unreadable", path.string());
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

std::string withoutBom(std::string text) {
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
  return text;
}

}  // namespace advpr
