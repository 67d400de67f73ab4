// Internal to libadvpr_core: which plugin call a thread is in, so that an
// exception or a fatal signal (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT)
// inside a plugin names the plugin, its kind and library, and where in the
// run it happened, instead of "unexpected error" or a bare status 139.
#pragma once
#include <advpr/error.hpp>
#include <advpr/interrupt.hpp>

#include <exception>
#include <string>

namespace advpr {

// Where a plugin is called from. The strings must outlive the call; `step`
// and `trial` may be updated while the scope is open (the handler reads them
// at the moment of the crash).
struct PluginCall {
  const char* kind = "";        // "detector", "navigator", ...
  const char* plugin = "";      // registered name
  const char* library = "";     // where it was loaded from
  const char* method = "";      // the manifest's method, or "" outside the loop
  const char* descriptor = "";
  int trial = -1;
  int step = -1;
  const char* what = "";        // the call: "detect", "decide", ...
};

// "detector 'x' (libx.so) in detect(), method 'm', descriptor 'd', trial 3, step 17"
std::string describe(const PluginCall& call);

// Marks the calling thread as inside `call` until destroyed (nests).
class PluginCallScope {
 public:
  explicit PluginCallScope(const PluginCall& call);
  ~PluginCallScope();
  PluginCallScope(const PluginCallScope&) = delete;
  PluginCallScope& operator=(const PluginCallScope&) = delete;

 private:
  const PluginCall* previous_;
};

// Runs one plugin call `what` at `step` with the thread marked as inside it:
// an exception (or, through the crash handlers, a fatal signal) names the
// plugin and where; an interrupt passes through as it is.
template <typename F>
auto guardedCall(PluginCall& call, const char* what, int step, F&& f) -> decltype(f()) {
  call.what = what;
  call.step = step;
  PluginCallScope scope(call);
  try {
    return f();
  } catch (const Interrupted&) {
    throw;
  } catch (const std::exception& e) {
    fail("{}: {}", describe(call), e.what());
  }
}

// Installs the fatal-signal handlers once per process: they print the
// thread's plugin call (if any) to stderr, then die of the same signal.
void installCrashHandlers();

}  // namespace advpr
