// The feature CSV reader on arbitrary text.
#include "fuzz_support.hpp"

#include <advpr/feature_io.hpp>

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::expectCleanErrors(
      [&] { advpr::parseFeatureCsv(std::string(reinterpret_cast<const char*>(data), size), "fuzz.csv"); });
  return 0;
}
