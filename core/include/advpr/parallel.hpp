// Work split across threads by index.
#pragma once
#include <functional>
#include <future>
#include <utility>

namespace advpr {

// `requested` threads; for 0 (or less) the run's limit (ThreadLimit), else one per core.
int threadCount(int requested);

// The threads a run may use -- the manifest's `threads`, the one place it
// lives -- while this object exists, as tbb::global_control limits TBB:
// every parallelFor (and threadCount) asked for 0 threads uses it, the
// kernel's stages and plugins alike. 0: one per core. Nested limits restore
// the outer one when they end.
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  int previous_;
};

// Runs `work(i)` for i in [0, n) on `threads` threads (0 = the run's limit, else all cores);
// results must be stored by index so they do not depend on the thread count.
// A signal stops it between items; the first exception is rethrown.
void parallelFor(int n, int threads, const std::function<void(int)>& work);

// first() here and second() on another thread, at the same time (the
// reference and the query traverse of a dataset); both results, or the
// exception of first() if it threw (second() is waited for), else second()'s.
template <typename First, typename Second>
auto sideBySide(First first, Second second) -> std::pair<decltype(first()), decltype(second())> {
  auto other = std::async(std::launch::async, std::move(second));
  try {
    auto mine = first();
    return {std::move(mine), other.get()};
  } catch (...) {
    if (other.valid()) other.wait();
    throw;
  }
}

}  // namespace advpr
