#include <advpr/hash.hpp>

#include <fmt/format.h>

namespace advpr {

std::string Hasher::hex() const { return fmt::format("{:016x}", state_); }

}  // namespace advpr
