#include "base/signal_stack.hpp"

#include <csignal>
#include <cstdlib>

namespace advpr {

void ensureSignalStack() {
  // Enough for the handler's write(2) calls; kept for the thread's life (the
  // kernel uses it until the thread ends, so it is never freed).
  constexpr std::size_t kSize = 64 * 1024;
  thread_local bool ready = false;
  if (ready) return;
  stack_t stack{};
  stack.ss_sp = std::malloc(kSize);
  if (!stack.ss_sp) return;
  stack.ss_size = kSize;
  stack.ss_flags = 0;
  if (sigaltstack(&stack, nullptr) == 0) ready = true;
  else std::free(stack.ss_sp);
}

}  // namespace advpr
