#include "base/signal_stack.hpp"

#include <csignal>
#include <cstdlib>

namespace advpr {

namespace {

// The calling thread's alternate stack, given back when the thread ends.
struct SignalStack {
  void* memory = nullptr;
  ~SignalStack() {
    if (!memory) return;
    stack_t off{};
    off.ss_flags = SS_DISABLE;
    sigaltstack(&off, nullptr);
    std::free(memory);
  }
};

}  // namespace

void ensureSignalStack() {
  // Enough for the handler's write(2) calls.
  constexpr std::size_t kSize = 64 * 1024;
  thread_local SignalStack mine;
  if (mine.memory) return;
  // A thread that has one already keeps it: AddressSanitizer gives each
  // thread its own and unmaps it when the thread ends.
  stack_t current{};
  if (sigaltstack(nullptr, &current) == 0 && !(current.ss_flags & SS_DISABLE)) return;
  stack_t stack{};
  stack.ss_sp = std::malloc(kSize);
  if (!stack.ss_sp) return;
  stack.ss_size = kSize;
  if (sigaltstack(&stack, nullptr) == 0) mine.memory = stack.ss_sp;
  else std::free(stack.ss_sp);
}

}  // namespace advpr
