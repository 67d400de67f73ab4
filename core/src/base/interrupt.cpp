#include <advpr/interrupt.hpp>

#include <atomic>
#include <csignal>
#include <cstring>

namespace advpr {

namespace {
std::atomic<int> received{0};

extern "C" void onSignal(int signal) {
  if (received.exchange(signal) != 0) {
    // Second signal: the user insists; stop now with the default action.
    std::signal(signal, SIG_DFL);
    std::raise(signal);
  }
}
}  // namespace

Interrupted::Interrupted(int signal)
    : Error(fmt::format("interrupted by {}: the run stopped before it finished; results of finished runs and "
                        "the parts of finished work units are kept -- run the same command again to resume",
                        signal == SIGTERM ? "SIGTERM" : "SIGINT")),
      signal_(signal) {}
Interrupted::~Interrupted() = default;

void installInterruptHandlers() {
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  // Past a file-size limit (ulimit -f) a write fails with EFBIG, which the
  // writers report naming the file; SIGXFSZ's default killed advpr without a word.
  std::signal(SIGXFSZ, SIG_IGN);
}

int interruptSignal() { return received.load(); }

void noteInterrupt(int signal) {
  int none = 0;
  received.compare_exchange_strong(none, signal);
}

void clearInterrupt() { received.store(0); }

void checkInterrupt() {
  if (const int s = received.load()) throw Interrupted(s);
}

}  // namespace advpr
