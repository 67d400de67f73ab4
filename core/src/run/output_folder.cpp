#include "run/output_folder.hpp"

#include "record/run_record.hpp"
#include "run/study.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <csignal>
#include <cerrno>
#include <unistd.h>

#include <cstdlib>
#include <algorithm>
#include <regex>
#include <sstream>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// The folder's lock; its text names the holder (pid, host, since when).
constexpr const char* kLock = ".advpr.lock";

// What advpr writes in an output folder: result files, its lock files, the
// plan, parts, report, trained detectors, a sweep's run folders, and the
// temporary files of an atomic write cut short.
bool isAdvprEntry(const fs::path& entry) {
  static const std::regex run_folder(R"(run\d{3,})"), temporary(R"(.*\.tmp\d*)");
  const std::string name = entry.filename().string();
  const auto& results = resultFileNames();
  return std::find(results.begin(), results.end(), name) != results.end() || name == "plan.json" ||
         name == "parts" || name == "report" || name == "detectors" || name == ".queue" || entry.extension() == ".lock" ||
         std::regex_match(name, run_folder) || std::regex_match(name, temporary);
}

// parts/ holds work-unit parts (*.part), their locks and the rejected/ ones; anything else is a user's.
bool isPartsFolder(const fs::path& parts) {
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(parts, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_directory() ? name != "rejected" : !(e.path().extension() == ".part" || e.path().extension() == ".lock" ||
                                                  name.find(".tmp") != std::string::npos))
      return false;
  }
  return true;
}

// Is `entry` (a child of the output folder) one of `own` or a folder above one?
bool holdsOwn(const fs::path& entry, const std::vector<fs::path>& own) {
  std::error_code ec;
  const fs::path e = fs::weakly_canonical(entry, ec);
  for (const auto& o : own) {
    const fs::path rel = fs::weakly_canonical(o, ec).lexically_relative(e);
    if (!rel.empty() && *rel.begin() != "..") return true;
  }
  return false;
}

// Up to three entries advpr did not write, for the message that refuses the folder.
std::string foreignEntries(const fs::path& folder, const std::vector<fs::path>& own) {
  std::string out;
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    if (isAdvprEntry(e.path()) && (e.path().filename() != "parts" || isPartsFolder(e.path()))) continue;
    if (holdsOwn(e.path(), own)) continue;  // the run's own cache folder, say
    if (n++ == 3) return out + ", ...";
    out += (out.empty() ? "" : ", ") + e.path().filename().string() + (e.is_directory() ? "/" : "");
  }
  return out;
}

// The files the report renderer listed as its own (tools/report_pages.py
// list_made: report/.advpr-report), then the folder if that emptied it. A
// report/ without the list is left: nothing in it is known to be advpr's.
void clearReport(const fs::path& report) {
  std::error_code ec;
  const fs::path list = report / ".advpr-report";
  if (!fs::is_regular_file(list, ec)) return;
  std::istringstream names(readFile(list));
  for (std::string name; std::getline(names, name);)
    if (!name.empty() && name.find('/') == std::string::npos && name != "." && name != "..")
      fs::remove(report / name, ec);
  fs::remove(list, ec);
  if (fs::is_empty(report, ec)) fs::remove(report, ec);
}


}  // namespace

void checkOutputFolder(const fs::path& output) {
  std::error_code ec;
  const fs::path folder = fs::weakly_canonical(fs::absolute(output), ec);
  const char* home = std::getenv("HOME");
  const bool is_home = home && *home && !ec && folder == fs::weakly_canonical(fs::path(home), ec);
  if (folder == folder.root_path() || is_home)
    fail("output={}: that is {}; advpr writes, replaces and deletes result files in its output folder: give it a "
         "folder of its own (e.g. output=results/NAME)", output.string(), is_home ? "your home folder" : "the filesystem root");
}

std::vector<std::string> resultFileNames() {
  std::vector<std::string> names = {"record.json", "manifest.resolved.yaml"};  // every run's
  for (const Study* study : studies())
    for (auto& file : study->resultFiles()) names.push_back(std::move(file));
  return names;
}

void clearResultFiles(const fs::path& folder) {
  std::error_code ec;
  for (const auto& name : resultFileNames()) fs::remove(folder / name, ec);
  // Parts advpr wrote (and set aside), then the folders if that emptied them: a user's file there stays.
  for (const fs::path dir : {folder / "parts" / "rejected", folder / "parts"}) {
    std::vector<fs::path> mine;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.is_regular_file() && (e.path().extension() == ".part" || e.path().extension() == ".lock")) mine.push_back(e.path());
    for (const auto& f : mine) fs::remove(f, ec);
    if (fs::is_directory(dir, ec) && fs::is_empty(dir, ec)) fs::remove(dir, ec);
  }
  clearReport(folder / "report");  // rendered from the files above: stale without them
}

// Temporary files of atomic writes whose writer is gone (SIGKILL mid-write:
// trials.csv.tmp<pid>, 2 MB each), in the folder and its run### folders.
// Only while holding the folder alone: a shard elsewhere may be writing.
void removeStaleTemporaries(const fs::path& base_output) {
  static const std::regex temporary(R"((.+)\.tmp(\d+))");
  std::vector<fs::path> folders = {base_output, base_output / "parts"};
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(base_output, ec))
    if (e.is_directory() && std::regex_match(e.path().filename().string(), std::regex(R"(run\d{3,})")))
      folders.insert(folders.end(), {e.path(), e.path() / "parts"});
  for (const auto& folder : folders) {
    std::vector<fs::path> stale;
    for (const auto& e : fs::directory_iterator(folder, ec)) {
      std::smatch m;
      const std::string name = e.path().filename().string();
      if (!e.is_regular_file() || !std::regex_match(name, m, temporary)) continue;
      const long pid = std::strtol(m[2].str().c_str(), nullptr, 10);
      const bool alive = pid > 0 && pid <= INT32_MAX && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
      const fs::path target = folder / m[1].str();
      if (!alive && (isAdvprEntry(target) || target.extension() == ".part")) stale.push_back(e.path());
    }
    for (const auto& f : stale) fs::remove(f, ec);
  }
}

OutputClaim::OutputClaim(const fs::path& base_output, bool shared, bool allow_foreign, const std::vector<fs::path>& own) {
  checkOutputFolder(base_output);
  std::error_code ec;
  const std::string foreign = fs::is_directory(base_output, ec) ? foreignEntries(base_output, own) : "";
  if (!foreign.empty() && !allow_foreign)
    fail("output folder '{}' holds files advpr did not write ({}); advpr replaces and deletes its result files in its "
         "output folder, so it takes an empty or new one: choose another output=..., or pass --force to use this one "
         "anyway", base_output.string(), foreign);
  ensureDirectory(base_output, "output folder");
  fd_ = ::open((base_output / kLock).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) fail("output folder '{}': cannot create its lock file {}", base_output.string(), kLock);
  if (::flock(fd_, (shared ? LOCK_SH : LOCK_EX) | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    std::string owner;
    try {
      owner = readFile(base_output / kLock);
    } catch (const Error&) {
    }
    while (!owner.empty() && owner.back() == '\n') owner.pop_back();
    fail("output folder '{}' is in use by another advpr ({}){}; wait for it to finish, or choose another output=...",
         base_output.string(), owner.empty() ? "unknown" : owner,
         shared ? "" : " -- shards of one plan share a folder, other runs do not");
  }
  if (!shared) removeStaleTemporaries(base_output);
  // Who holds it, for the message another process gets (shards: the first one names them all).
  struct stat st {};
  if (!shared || (::fstat(fd_, &st) == 0 && st.st_size == 0)) {
    const std::string who = fmt::format("pid {} on {}, since {}{}\n", ::getpid(), hostName(), utcTimestamp(),
                                        shared ? ", with other shards" : "");
    if (::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, who.data(), who.size(), 0) < 0) {
      // the lock holds without the note; only the message to another process is poorer
    }
  }
}

OutputClaim::~OutputClaim() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

}  // namespace advpr
