// Internal: a whole text cell read as a number, or nothing. strtod's decimal
// grammar with spaces around it allowed and nothing else: "1.23abc" and "0abc"
// are not numbers (strtod and stod stop early and call them 1.23 and 0), nor
// is a C hexadecimal float such as "0x5" (strtod reads it as 5).
#pragma once
#include <cctype>
#include <cstdlib>
#include <optional>
#include <string>

namespace advpr {

namespace detail {
template <typename T, typename Parse>
std::optional<T> strictParse(const std::string& cell, Parse parse) {
  const char* begin = cell.c_str();
  const char* digits = begin;
  while (*digits && std::isspace(static_cast<unsigned char>(*digits))) ++digits;
  if (*digits == '+' || *digits == '-') ++digits;
  if (digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X')) return std::nullopt;
  char* end = nullptr;
  const T value = parse(begin, &end);
  if (end == begin) return std::nullopt;
  while (*end && std::isspace(static_cast<unsigned char>(*end))) ++end;
  if (*end) return std::nullopt;
  return value;
}
}  // namespace detail

inline std::optional<double> strictDouble(const std::string& cell) {
  return detail::strictParse<double>(cell, [](const char* s, char** e) { return std::strtod(s, e); });
}
inline std::optional<float> strictFloat(const std::string& cell) {
  return detail::strictParse<float>(cell, [](const char* s, char** e) { return std::strtof(s, e); });
}
// Digits only, at most `most`: "3x", "-5", "1e3", " 7" and "" are not whole
// numbers (stoi reads "3x" as 3 and throws a bare "stoi" on "abc").
inline std::optional<unsigned long long> strictWhole(const std::string& digits, unsigned long long most) {
  if (digits.empty() || digits.size() > 20 || digits.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  unsigned long long value = 0;
  for (char c : digits) {
    const auto digit = static_cast<unsigned long long>(c - '0');
    if (value > (most - digit) / 10) return std::nullopt;  // past `most` (or 2^64): refused, never wrapped
    value = value * 10 + digit;
  }
  return value;
}

}  // namespace advpr
