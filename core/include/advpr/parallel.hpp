// Work split across threads by index.
#pragma once
#include <functional>

namespace advpr {

// Runs `work(i)` for i in [0, n) on `threads` threads (0 = all cores);
// results must be stored by index so they do not depend on the thread count.
// A signal stops it between items; the first exception is rethrown.
void parallelFor(int n, int threads, const std::function<void(int)>& work);

}  // namespace advpr
