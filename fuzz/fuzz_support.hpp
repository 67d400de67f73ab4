// What every fuzz target accepts: an advpr::Error (a clear message) is the
// right answer to bad input; any other exception, a crash, a hang or a
// sanitizer report is a finding.
#pragma once
#include <advpr/error.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>

namespace fuzz {

template <typename F>
void expectCleanErrors(F&& f) {
  try {
    f();
  } catch (const advpr::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz finding: not an advpr::Error: %s\n", e.what());
    std::abort();
  }
}

}  // namespace fuzz
