// One name table per enum, beside the enum: the names its toString()
// prints, that manifests and parameters parse, and that error messages list,
// so the three can never drift apart. An enum opts in with
//   ADVPR_ENUM_NAMES(Placement, {Placement::Noise, "noise"}, {Placement::Patch, "patch"});
// next to its declaration, and gets enumName(), enumFromName() and enumNames().
#pragma once
#include <algorithm>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace advpr {

// Specialised by ADVPR_ENUM_NAMES: `table` lists every value with its name.
template <typename Enum>
struct EnumNames;

template <typename Enum>
const char* enumName(Enum value) {
  for (const auto& [v, name] : EnumNames<Enum>::table)
    if (v == value) return name;
  return "?";  // only a value outside the enum (a cast) has no name
}

template <typename Enum>
std::optional<Enum> enumFromName(std::string_view text) {
  for (const auto& [v, name] : EnumNames<Enum>::table)
    if (text == name) return v;
  return std::nullopt;
}

// Every name, in table order (for "one of: ..." messages and parameter choices).
template <typename Enum>
std::vector<std::string> enumNames() {
  std::vector<std::string> out;
  for (const auto& entry : EnumNames<Enum>::table) out.emplace_back(entry.second);
  return out;
}

}  // namespace advpr

#define ADVPR_ENUM_NAMES(Enum, ...)                                                  \
  template <>                                                                        \
  struct advpr::EnumNames<advpr::Enum> {                                             \
    static constexpr std::pair<advpr::Enum, const char*> table[] = {__VA_ARGS__};   \
  }
