#include <advpr/interrupt.hpp>
#include <advpr/parallel.hpp>

#include "base/signal_stack.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace advpr {

namespace {
std::atomic<int> run_limit{0};
}  // namespace

ThreadLimit::ThreadLimit(int threads) : previous_(run_limit.exchange(std::max(threads, 0))) {}
ThreadLimit::~ThreadLimit() { run_limit = previous_; }

int threadCount(int requested) {
  if (requested > 0) return requested;
  if (const int limit = run_limit; limit > 0) return limit;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void parallelFor(int n, int threads, const std::function<void(int)>& work) {
  threads = std::min(threadCount(threads), std::max(n, 1));
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (int i; (i = next++) < n;) {
      try {
        checkInterrupt();  // a signal stops the work between items
        work(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n;  // stop handing out work
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t)
    pool.emplace_back([&] {
      ensureSignalStack();  // a plugin that overflows this thread's stack is still named
      worker();
    });
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace advpr
