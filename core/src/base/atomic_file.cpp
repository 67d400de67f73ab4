#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>

#include <fstream>
#include <cstring>
#include <cerrno>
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
    errno = 0;
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      const int why = errno;
      std::error_code ec;
      fs::remove(tmp, ec);  // no partial file left behind
      fail("writing '{}' failed ({}): {}", tmp.string(), why ? std::strerror(why) : "disk full?",
           why == EFBIG ? "the file-size limit (ulimit -f) is below what this file needs; raise it"
                        : "free space on that disk or write elsewhere");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) fail("cannot move '{}' to '{}': {}", tmp.string(), path.string(), ec.message());
}

std::string readFile(const fs::path& path) {
  // An ifstream opens a folder on Linux and reports a size it cannot read.
  std::error_code ec;
  if (fs::is_directory(path, ec)) fail("cannot read '{}': it is a folder, not a file", path.string());
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot read '{}': the file is missing or unreadable", path.string());
  // One allocation of the file's size and one read: a stringstream grows by
  // copies (a 51 MB cache file took ~0.5 s that way). Files that do not say
  // their size (pipes, /proc) are read in chunks.
  std::string out;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size > 0) {
    out.resize(static_cast<std::size_t>(size));
    in.seekg(0, std::ios::beg);
    in.read(out.data(), size);
    out.resize(static_cast<std::size_t>(in.gcount()));
    if (in.gcount() == size) {
      char extra;
      if (!in.read(&extra, 1)) return out;  // the common case: exactly the size it said
      out.push_back(extra);
    }
  } else {
    in.clear();
    in.seekg(0, std::ios::beg);
  }
  // Bounded: a source that never ends (/dev/zero, a link to it) would
  // otherwise be read until memory runs out.
  const std::size_t start = out.size();
  char chunk[65536];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    out.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (out.size() - start > kUnsizedReadLimit)
      fail("cannot read '{}': it gave more than {} MiB without saying its size or ending (a device such as /dev/zero, "
           "or a link to one?); advpr reads regular files, and at most {} MiB from a pipe", path.string(),
           kUnsizedReadLimit >> 20, kUnsizedReadLimit >> 20);
  }
  return out;
}

std::string withoutBom(std::string text) {
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
  return text;
}

}  // namespace advpr
