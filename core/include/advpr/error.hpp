// Errors raised by advpr. Every error says what was wrong, where (file, field,
// line when known) and how to fix it; callers print what() and exit non-zero.
#pragma once
#include <fmt/format.h>
#include <stdexcept>
#include <string>

namespace advpr {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
  throw Error(fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace advpr
