#include "plugin/call_guard.hpp"

#include "base/signal_stack.hpp"

#include <fmt/format.h>

#include <csignal>
#include <cstring>
#include <mutex>
#include <unistd.h>

namespace advpr {

namespace {

thread_local const PluginCall* current_call = nullptr;

// Async-signal-safe output: write(2) of fixed strings and decimal numbers.
void put(const char* s) {
  if (s) (void)!write(STDERR_FILENO, s, std::strlen(s));
}
void putNumber(long long v) {
  char buf[24];
  int n = 0;
  const bool negative = v < 0;
  unsigned long long u = negative ? 0ULL - static_cast<unsigned long long>(v) : static_cast<unsigned long long>(v);
  do {
    buf[n++] = static_cast<char>('0' + u % 10);
    u /= 10;
  } while (u && n < 22);
  if (negative) buf[n++] = '-';
  char out[24];
  for (int i = 0; i < n; ++i) out[i] = buf[n - 1 - i];
  (void)!write(STDERR_FILENO, out, static_cast<std::size_t>(n));
}

void onFatalSignal(int sig) {
  const char* name = sig == SIGSEGV ? "SIGSEGV" : sig == SIGBUS ? "SIGBUS" : sig == SIGFPE ? "SIGFPE"
                     : sig == SIGILL  ? "SIGILL" : "SIGABRT";
  put("advpr: fatal signal ");
  put(name);
  if (const PluginCall* c = current_call) {
    put(" inside ");
    put(c->kind);
    put(" plugin '");
    put(c->plugin);
    put("' (");
    put(c->library);
    put(") in ");
    put(c->what);
    put("()");
    if (*c->method) {
      put(", method '");
      put(c->method);
      put("'");
    }
    if (*c->descriptor) {
      put(", descriptor '");
      put(c->descriptor);
      put("'");
    }
    if (c->trial >= 0) {
      put(", trial ");
      putNumber(c->trial);
    }
    if (c->step >= 0) {
      put(", step ");
      putNumber(c->step);
    }
    put("; nothing of the unfinished run was written\n");
  } else {
    put(" outside any plugin call\n");
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

std::string describe(const PluginCall& c) {
  std::string s = fmt::format("{} plugin '{}' ({}) in {}()", c.kind, c.plugin, c.library, c.what);
  if (*c.method) s += fmt::format(", method '{}'", c.method);
  if (*c.descriptor) s += fmt::format(", descriptor '{}'", c.descriptor);
  if (c.trial >= 0) s += fmt::format(", trial {}", c.trial);
  if (c.step >= 0) s += fmt::format(", step {}", c.step);
  return s;
}

PluginCallScope::PluginCallScope(const PluginCall& call) : previous_(current_call) { current_call = &call; }
PluginCallScope::~PluginCallScope() { current_call = previous_; }

void installCrashHandlers() {
  ensureSignalStack();  // the calling (main) thread's
  static std::once_flag once;
  std::call_once(once, [] {
    // On the thread's alternate stack (base/signal_stack.hpp): a stack overflow is reported too.
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) {
      struct sigaction action {};
      action.sa_handler = onFatalSignal;
      sigemptyset(&action.sa_mask);
      action.sa_flags = SA_ONSTACK;
      sigaction(sig, &action, nullptr);
    }
  });
}

}  // namespace advpr
