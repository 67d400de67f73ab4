// The .npy reader on arbitrary bytes.
#include "fuzz_support.hpp"

#include <advpr/feature_io.hpp>

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::expectCleanErrors([&] { advpr::parseNpy(std::string(reinterpret_cast<const char*>(data), size), "fuzz.npy"); });
  return 0;
}
