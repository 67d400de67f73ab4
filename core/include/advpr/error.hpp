// Errors raised by advpr. Every error says what was wrong, where (file, field,
// line when known) and how to fix it; callers print what() and exit non-zero.
#pragma once
#include <fmt/format.h>
#include <stdexcept>
#include <string>

namespace advpr {

// The destructor is defined in libadvpr_core (error.cpp) so that Error's
// vtable and type_info live there, not in each plugin: an Error thrown by a
// plugin must stay printable after that plugin's library is unloaded while
// the exception unwinds to main().
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  Error(const Error&) = default;
  Error& operator=(const Error&) = default;
  ~Error() override;
};

template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
  throw Error(fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace advpr
