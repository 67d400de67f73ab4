// Internal to libadvpr_core: a vector that a part's JSON stores as raw bytes
// (CBOR binary), for a payload's large arrays of numbers: millions of errors
// or scores go through ADVPR_JSON_FIELDS like any member, bit for bit, NaN
// included, and at the cost of a copy.
#pragma once
#include <advpr/error.hpp>

#include "record/run_record.hpp"

#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>
#include <vector>

namespace advpr {

template <typename T>
struct PackedArray : std::vector<T> {
  static_assert(std::is_trivially_copyable_v<T>);
  using std::vector<T>::vector;
  PackedArray() = default;
  PackedArray(std::vector<T> values) : std::vector<T>(std::move(values)) {}  // NOLINT: a vector is one
};

template <typename T>
void to_json(Json& j, const PackedArray<T>& values) {
  std::vector<std::uint8_t> bytes(values.size() * sizeof(T));
  if (!bytes.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
  j = Json::binary_t(std::move(bytes));
}

// Fails (advpr::Error, without the file: the part reader adds it) when the
// bytes are not whole values; a member that is not binary is Json's type error.
template <typename T>
void from_json(const Json& j, PackedArray<T>& values) {
  const auto& bytes = j.get_binary();
  if (bytes.size() % sizeof(T) != 0)
    fail("a packed array has {} bytes, not a multiple of its value's {}", bytes.size(), sizeof(T));
  values.assign(bytes.size() / sizeof(T), T{});
  if (!values.empty()) std::memcpy(values.data(), bytes.data(), bytes.size());
}

}  // namespace advpr
