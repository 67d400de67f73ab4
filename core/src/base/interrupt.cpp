#include <advpr/interrupt.hpp>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>

namespace advpr {

namespace {
std::atomic<int> received{0};
std::atomic<long long> received_at_ms{0};  // CLOCK_MONOTONIC, when the first signal arrived
std::atomic<bool> owned{false};            // advpr's handlers are the process's (the CLI; the door during a call)
std::atomic<long long> grace_ms{10000};

long long monotonicMs() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);  // async-signal-safe
  return static_cast<long long>(t.tv_sec) * 1000 + t.tv_nsec / 1000000;
}

extern "C" void onSignal(int signal) {
  if (received.exchange(signal) != 0) {
    // Second signal: the user insists; stop now with the default action.
    std::signal(signal, SIG_DFL);
    std::raise(signal);
  }
  received_at_ms.store(monotonicMs());
}

void say(const char* text) {
  const ssize_t ignored = ::write(2, text, std::strlen(text));
  (void)ignored;
}

// Every 100 ms while advpr owns the signals: a handler a plugin put in place
// of advpr's is replaced again (a plugin cannot keep SIGTERM from stopping
// advpr), and once a signal has waited past the grace period for a safe point
// -- a plugin call that does not return, a read that blocks -- the process
// ends with the signal's status. Finished parts and runs are on disk already.
void watch() {
  bool told = false;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (!owned.load()) continue;
    for (int s : {SIGINT, SIGTERM}) {
      struct sigaction now {};
      if (sigaction(s, nullptr, &now) == 0 && now.sa_handler != onSignal) {
        std::signal(s, onSignal);
        if (!told) say("advpr: a plugin replaced advpr's SIGINT/SIGTERM handler; advpr's is back in place\n");
        told = true;
      }
    }
    const int s = received.load();
    if (s != 0 && monotonicMs() - received_at_ms.load() > grace_ms.load()) {
      say(s == SIGTERM ? "\nadvpr: stopped by SIGTERM" : "\nadvpr: stopped by SIGINT");
      say(": a plugin call or a blocking read did not reach a safe point within the grace period "
          "(ADVPR_STOP_GRACE_S); the parts of finished work units and finished runs are kept -- run the same "
          "command again to resume\n");
      ::_exit(128 + s);
    }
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
  static std::once_flag started;
  std::call_once(started, [] {
    if (const char* text = std::getenv("ADVPR_STOP_GRACE_S"); text && *text) {
      char* end = nullptr;
      const double seconds = std::strtod(text, &end);
      if (*end == '\0' && seconds >= 0 && seconds < 1e6) grace_ms.store(static_cast<long long>(seconds * 1000));
    }
    std::thread(watch).detach();
  });
  owned.store(true);
}

void releaseInterruptHandlers() { owned.store(false); }

int interruptSignal() { return received.load(); }

void noteInterrupt(int signal) {
  int none = 0;
  if (received.compare_exchange_strong(none, signal)) received_at_ms.store(monotonicMs());
}

void clearInterrupt() { received.store(0); }

void checkInterrupt() {
  if (const int s = received.load()) throw Interrupted(s);
}

}  // namespace advpr
