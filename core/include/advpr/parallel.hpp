// Work split across threads by index.
#pragma once
#include <functional>
#include <future>
#include <utility>

namespace advpr {

// `requested` threads, or one per core for 0 (or less).
int threadCount(int requested);

// Runs `work(i)` for i in [0, n) on `threads` threads (0 = all cores);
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
