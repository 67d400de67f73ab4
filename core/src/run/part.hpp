// Internal to libadvpr_core: the result of one work unit, as written by the
// process that computed it and read by the one that merges the run. Binary
// (CBOR through nlohmann-json, the error samples as raw float arrays) so that
// every double and float -- NaN included -- comes back bit for bit: a merged
// run is byte-identical to one computed in a single process.
#pragma once
#include <advpr/error.hpp>

#include "loop/detector_evaluation.hpp"
#include "loop/paradigm.hpp"
#include "record/run_record.hpp"
#include "results/results.hpp"

#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace advpr {

// What each study's units carry (run/studies/): one alternative per study.
struct ParadigmPart {  // one descriptor's cells, per method, for the unit's trials
  std::vector<std::string> methods;
  std::vector<CellResult> cells;
};
// A study registered from outside the kernel's list (registerStudy) carries JSON.
using PartPayload = std::variant<ParadigmPart, AblationResult, DetectorEvaluationResult, Json>;

struct Part {
  std::string unit, study, result_hash, inputs_hash, host, started, finished;
  double seconds = 0, simulation_seconds = 0;
  long long steps = 0;
  std::vector<DescriptorRecord> descriptors;  // the descriptors this unit described
  PartPayload payload;
};

void writePart(const std::filesystem::path& file, const Part& part);
// Fails naming the file and what is wrong when it is not an intact part:
// truncated, damaged (its checksum does not match), of another format.
Part readPart(const std::filesystem::path& file);
// The same from a part file's bytes (`file` only names it in errors).
Part partFromBytes(const std::string& bytes, const std::filesystem::path& file);
// A part file's bytes around a CBOR body, its checksum filled in (writePart's
// envelope; fuzz/fuzz_part.cpp feeds the reader bodies this way).
std::string partEnvelope(const std::string& body);

// Raw bytes of trivially copyable values, for a payload's large arrays.
template <typename T>
Json::binary_t bytesOf(const std::vector<T>& values) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::vector<std::uint8_t> bytes(values.size() * sizeof(T));
  if (!bytes.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
  return Json::binary_t(std::move(bytes));
}

template <typename T>
std::vector<T> valuesOf(const Json& j, const std::filesystem::path& file) {
  const auto& bytes = j.get_binary();
  if (bytes.size() % sizeof(T) != 0)
    fail("{}: a binary field has {} bytes, not a multiple of {}", file.string(), bytes.size(), sizeof(T));
  std::vector<T> values(bytes.size() / sizeof(T));
  if (!values.empty()) std::memcpy(values.data(), bytes.data(), bytes.size());
  return values;
}

}  // namespace advpr
