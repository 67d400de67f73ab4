// Internal to libadvpr_core: how deep a CBOR document nests, before
// nlohmann::json's recursive reader meets it (a part file 200,000 arrays
// deep would overflow the stack; advpr's parts nest a few levels). Arrays,
// maps, tags and indefinite-length strings count a level each.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace advpr {

inline constexpr int kMaxCborDepth = 64;

// The deepest nesting in `bytes`, counted with an explicit stack; stops
// counting past kMaxCborDepth + 1. Malformed or truncated input ends the
// count early (the parser reports it).
inline int cborDepth(const std::string& bytes) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data());
  const std::size_t n = bytes.size();
  std::size_t at = 0;
  std::vector<long long> open;  // items still due in each open container; -1: until a break
  int deepest = 0;
  auto argument = [&](std::uint8_t info, std::uint64_t& value) {
    if (info < 24) return value = info, true;
    const int width = info == 24 ? 1 : info == 25 ? 2 : info == 26 ? 4 : info == 27 ? 8 : 0;
    if (width == 0 || at + width > n) return false;
    value = 0;
    for (int k = 0; k < width; ++k) value = (value << 8) | p[at++];
    return true;
  };
  auto finishItem = [&] {  // an item ended: close every container it completed
    while (!open.empty() && open.back() > 0 && --open.back() == 0) open.pop_back();
  };
  while (at < n && deepest <= kMaxCborDepth) {
    const std::uint8_t head = p[at++], major = head >> 5, info = head & 31;
    if (head == 0xff) {  // break: ends the innermost indefinite container
      if (open.empty() || open.back() != -1) return deepest;
      open.pop_back();
      finishItem();
      continue;
    }
    if (info == 31 && (major == 2 || major == 3 || major == 4 || major == 5)) {
      open.push_back(-1);
      deepest = std::max<int>(deepest, static_cast<int>(open.size()));
      continue;
    }
    std::uint64_t value = 0;
    if (!argument(info, value)) return deepest;
    if (major == 2 || major == 3) {
      if (value > n - at) return deepest;
      at += static_cast<std::size_t>(value);
      finishItem();
    } else if (major == 4 || major == 5 || major == 6) {
      const std::uint64_t items = major == 6 ? 1 : major == 5 ? 2 * value : value;
      if (items == 0) {
        finishItem();
        continue;
      }
      if (items > n) return deepest;  // more items than bytes left: malformed
      open.push_back(static_cast<long long>(items));
      deepest = std::max<int>(deepest, static_cast<int>(open.size()));
    } else {
      finishItem();  // integers, simple values and floats
    }
  }
  return deepest;
}

}  // namespace advpr
