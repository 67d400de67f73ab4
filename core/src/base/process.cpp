#include <advpr/process.hpp>

#include <unistd.h>

#include <atomic>

namespace advpr {

namespace {
// Set when the library loads, in advpr's own process, before anything forks.
std::atomic<pid_t> own_process{::getpid()};
}  // namespace

bool inAdvprProcess() { return ::getpid() == own_process.load(); }

void adoptForkedChild() { own_process.store(::getpid()); }

}  // namespace advpr
