// Internal: an alternate signal stack for the calling thread, so that the
// crash handler (plugin/call_guard.cpp) still runs -- and names the plugin
// call -- when a plugin overflows the thread's own stack (a Python plugin
// recursing through C, a runaway recursion in a C++ one). Each thread
// advpr starts calls it once; the handlers are installed with SA_ONSTACK.
#pragma once

namespace advpr {

void ensureSignalStack();

}  // namespace advpr
