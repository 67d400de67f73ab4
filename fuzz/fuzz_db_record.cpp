// The results database's record reader (`advpr db add`: db/run_row.hpp) on
// arbitrary record.json bodies: a typed runs row or a clear error, never a
// crash, a hang, a JSON library exception or a value of the wrong type.
#include "fuzz_support.hpp"

#include "db/run_row.hpp"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz::expectCleanErrors([&] { (void)advpr::db::parseRunRecord(text, "fuzz/record.json", "run000"); });
  return 0;
}
