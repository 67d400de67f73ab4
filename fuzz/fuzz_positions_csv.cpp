// The positions CSV reader (name,x,y[,t]) on arbitrary text.
#include "fuzz_support.hpp"

#include "data/dataset.hpp"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::expectCleanErrors(
      [&] { advpr::parsePositionCsv(std::string(reinterpret_cast<const char*>(data), size), "fuzz-positions.csv"); });
  return 0;
}
