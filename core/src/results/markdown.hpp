// Internal to libadvpr_core: pieces of the Markdown tables the result writers share.
#pragma once
#include <cstddef>
#include <string>

namespace advpr {

// The line under a table's header, starting with the newline that ends the
// header: `left` left-aligned columns (labels), then `right` right-aligned
// ones (numbers).
inline std::string markdownRule(std::size_t left, std::size_t right) {
  std::string rule = "\n|";
  for (std::size_t k = 0; k < left; ++k) rule += "---|";
  for (std::size_t k = 0; k < right; ++k) rule += "---:|";
  return rule + "\n";
}

}  // namespace advpr
