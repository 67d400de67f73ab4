// Internal to libadvpr_core: the result of one work unit, as written by the
// process that computed it and read by the one that merges the run. Binary
// (CBOR through nlohmann-json, large arrays as raw bytes: record/packed_array.hpp) so that
// every double and float -- NaN included -- comes back bit for bit: a merged
// run is byte-identical to one computed in a single process.
#pragma once
#include <advpr/error.hpp>

#include "record/run_record.hpp"

#include <any>
#include <filesystem>
#include <string>
#include <vector>

namespace advpr {

// What a unit's study computed (the study's own type: run/study.hpp StudyOf).
using PartPayload = std::any;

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

}  // namespace advpr
