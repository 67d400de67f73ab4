// Internal to libadvpr_core: what is stored with every run (OMPL-style
// benchmark record: host, seed, configuration, timings, hashes) as plain
// data, and the one JSON serialiser for it (nlohmann-json). record.json is
// written last: its "complete": true marks the run as finished.
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace advpr {

using Json = nlohmann::ordered_json;  // keys in the order written: records read top-down

struct DescriptorRecord {
  std::string label, plugin, params;
  std::filesystem::path reference_features, query_features;  // the cached .npy files, reusable with the precomputed plugin
  int dim = 0;
  double seconds = 0;
  bool cached = false;
};

struct DatasetRecord {
  std::string name;
  std::size_t reference_frames = 0, query_frames = 0;
  std::string unit, unit_note, unit_label;
  double tolerance = 0;
};

struct RunRecord {
  std::string host, started, finished;
  double seconds = 0;  // compute time of the run's work units, summed over processes
  std::uint64_t seed = 0;
  int trials = 0, threads = 0;
  std::string manifest_file;
  std::vector<std::string> overrides;
  std::string sweep_point, kind;
  DatasetRecord dataset;
  std::vector<DescriptorRecord> descriptors;
  long long steps = 0;
  double simulation_seconds = 0;
  std::size_t work_units = 1;
  std::vector<std::string> hosts;  // every host that computed a part of it
  std::string manifest_hash, inputs_hash, resolved_manifest;
};

Json toJson(const DescriptorRecord& r);
DescriptorRecord descriptorRecordFrom(const Json& j);
Json toJson(const DatasetRecord& r);
DatasetRecord datasetRecordFrom(const Json& j);
// record.json's text (version, ABI, hardware threads and "complete": true added).
std::string recordJson(const RunRecord& r);

// The fields of a finished record.json that decide whether a run is done.
struct RecordStatus {
  std::string manifest_hash, inputs_hash;
};
// nullopt when the folder holds no complete record (absent, unreadable, half-written).
std::optional<RecordStatus> finishedRecord(const std::filesystem::path& dir);

std::string hostName();
std::string utcTimestamp();

}  // namespace advpr
