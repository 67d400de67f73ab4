// A comma-separated list of names a detector parameter picks from (carson's
// factors, claxton's vectors): spaces dropped, each name one of `allowed`,
// none twice, at least one; the errors name the parameter and the choices.
#pragma once
#include <advpr/error.hpp>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

namespace advpr {

inline std::vector<std::string> parseNameList(const std::string& text, const std::vector<std::string>& allowed,
                                              const std::string& param, const std::string& choices) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string name; std::getline(in, name, ',');) {
    name.erase(std::remove(name.begin(), name.end(), ' '), name.end());
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end())
      fail("{}: '{}' is not one of: {}", param, name, choices);
    if (std::find(out.begin(), out.end(), name) != out.end()) fail("{}: '{}' is listed twice", param, name);
    out.push_back(name);
  }
  if (out.empty()) fail("{} names none; list some of: {}", param, choices);
  return out;
}

}  // namespace advpr
