// Internal to libadvpr_core: an exclusive lock on a file, for work that
// several processes (MPI ranks, SLURM array tasks, shard processes) may start
// at once on a shared filesystem -- computing a descriptor's cached features,
// training a detector model, merging a run. POSIX record locks (fcntl), which
// NFS and Lustre honour, unlike flock on some of them; the kernel drops the
// lock when its process dies, so a killed rank never leaves a stale lock.
// Within one process the executor never takes the same lock twice at once.
#pragma once
#include <filesystem>
#include <ostream>
#include <string>

namespace advpr {

class FileLock {
 public:
  // Blocks until `lock_file` (created if missing) is locked; if another
  // process holds it, says so on `log` (what: "features of NetVLAD") first.
  FileLock(const std::filesystem::path& lock_file, const std::string& what, std::ostream* log);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace advpr
