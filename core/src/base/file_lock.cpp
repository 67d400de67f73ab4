#include "base/file_lock.hpp"

#include <advpr/error.hpp>
#include <advpr/interrupt.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace advpr {

namespace {

struct flock wholeFile(short type) {
  struct flock lock {};
  lock.l_type = type;
  lock.l_whence = SEEK_SET;
  lock.l_start = 0;
  lock.l_len = 0;  // to the end, however long
  return lock;
}

}  // namespace

FileLock::FileLock(const std::filesystem::path& lock_file, const std::string& what, std::ostream* log) {
  std::error_code ec;
  std::filesystem::create_directories(lock_file.parent_path(), ec);
  fd_ = ::open(lock_file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    fail("cannot create the lock file '{}' ({}); check that its folder is writable", lock_file.string(),
         std::strerror(errno));
  struct flock lock = wholeFile(F_WRLCK);
  if (::fcntl(fd_, F_SETLK, &lock) == 0) return;
  if (errno != EACCES && errno != EAGAIN) {
    const int err = errno;
    ::close(fd_);
    fail("cannot lock '{}' ({}); the filesystem may not support POSIX locks", lock_file.string(), std::strerror(err));
  }
  if (log) *log << "  waiting for another process working on " << what << " (" << lock_file.string() << ")\n" << std::flush;
  while (::fcntl(fd_, F_SETLKW, &lock) != 0) {
    if (errno == EINTR && interruptSignal() == 0) continue;
    if (errno == EINTR) {  // SIGINT/SIGTERM while waiting: stop here
      ::close(fd_);
      checkInterrupt();
    }
    const int err = errno;
    ::close(fd_);
    fail("cannot lock '{}' ({})", lock_file.string(), std::strerror(err));
  }
}

FileLock::~FileLock() {
  if (fd_ < 0) return;
  struct flock lock = wholeFile(F_UNLCK);
  ::fcntl(fd_, F_SETLK, &lock);
  ::close(fd_);
}

}  // namespace advpr
