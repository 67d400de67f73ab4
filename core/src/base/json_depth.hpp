// Internal to libadvpr_core: how deep a JSON text nests, before any parser
// recurses into it. nlohmann::json parses recursively, so a record.json
// nested 200,000 deep overflowed the stack (`db add` exited 139); advpr's
// own records nest a few levels.
#pragma once
#include <advpr/error.hpp>

#include <algorithm>
#include <filesystem>
#include <string>

namespace advpr {

inline constexpr int kMaxJsonDepth = 64;

// The deepest nesting of arrays and objects in `text`, strings skipped
// (escapes included); stops counting past kMaxJsonDepth + 1.
inline int jsonDepth(const std::string& text) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size() && deepest <= kMaxJsonDepth; ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

// Refuses, naming the file, a text nested deeper than any record advpr writes.
inline void checkJsonDepth(const std::string& text, const std::filesystem::path& file) {
  if (jsonDepth(text) > kMaxJsonDepth)
    fail("{}: JSON nested more than {} levels deep; advpr's records nest a few levels, so this file is not one "
         "advpr wrote (run the manifest again to rewrite it)", file.string(), kMaxJsonDepth);
}

}  // namespace advpr
