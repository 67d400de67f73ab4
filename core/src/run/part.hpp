// Internal to libadvpr_core: the result of one work unit, as written by the
// process that computed it and read by the one that merges the run. Binary
// (CBOR through nlohmann-json, the error samples as raw float arrays) so that
// every double and float -- NaN included -- comes back bit for bit: a merged
// run is byte-identical to one computed in a single process.
#pragma once
#include "results/run_record.hpp"

#include <advpr/paradigm.hpp>
#include <advpr/results.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace advpr {

struct Part {
  std::string unit, manifest_hash, inputs_hash, host, started, finished;
  double seconds = 0, simulation_seconds = 0;
  long long steps = 0;
  std::vector<DescriptorRecord> descriptors;  // the descriptors this unit described
  // Paradigm units: one descriptor's cells, per method, for the unit's trials.
  std::vector<std::string> methods;
  std::vector<CellResult> cells;
  // Ablation units (sample.descriptor indexes `descriptors`).
  AblationResult ablation;
  // Detector evaluation: its Markdown table; its files wait in filesDir().
  std::string table;
};

void writePart(const std::filesystem::path& file, const Part& part);
// Fails naming the file when it is not a readable part.
Part readPart(const std::filesystem::path& file);
// Where a unit that writes files of its own (detector evaluation) puts them until the merge.
std::filesystem::path filesDir(const std::filesystem::path& part_file);

}  // namespace advpr
