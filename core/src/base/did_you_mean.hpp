// Internal to advpr: the suggestion a message about an unknown name makes
// (a manifest key, a plugin parameter).
#pragma once
#include <string>
#include <vector>

namespace advpr {

// "; did you mean 'x'?" for the closest of `known` to `word` (a few edits
// away at most), or "".
std::string didYouMean(const std::string& word, const std::vector<std::string>& known);

}  // namespace advpr
