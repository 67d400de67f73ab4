// 64-bit FNV-1a: content hashes for the feature cache and run records.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

namespace advpr {
class Hasher {
 public:
  Hasher& add(std::string_view bytes) {
    for (unsigned char c : bytes) state_ = (state_ ^ c) * 0x100000001B3ULL;
    return *this;
  }
  std::uint64_t value() const { return state_; }
  std::string hex() const;

 private:
  std::uint64_t state_ = 0xCBF29CE484222325ULL;
};
}  // namespace advpr
