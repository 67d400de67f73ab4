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

// What identifies a run, set once when it is planned: the plan carries it to
// every process and the merge writes it into the record (one struct, no field copies).
struct RunIdentity {
  std::string sweep_point;
  std::vector<std::string> overrides;
  std::string manifest_file, kind, manifest_hash, inputs_hash, resolved_manifest;
  // The manifest's hash without paths, cache, output and threads (run/plan.cpp
  // resultHash): with inputs_hash, what a part's and a finished run's numbers depend on.
  std::string result_hash;
  std::uint64_t seed = 0;
  int trials = 0, threads = 0;
  DatasetRecord dataset;
};

struct RunRecord {
  RunIdentity run;
  std::string host, started, finished;
  double seconds = 0;  // compute time of the run's work units, summed over processes
  std::vector<DescriptorRecord> descriptors;
  long long steps = 0;
  double simulation_seconds = 0;
  std::size_t work_units = 1;
  std::vector<std::string> hosts;  // every host that computed a part of it
};

Json toJson(const DescriptorRecord& r);
DescriptorRecord descriptorRecordFrom(const Json& j);
// JSON member by member, each key the member's name: nlohmann's
// NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE for the ordered Json advpr writes (in
// 3.11 the library's macro serves nlohmann::json only). Fields in order.
#define ADVPR_JSON_FIELDS(Type, ...)                                                                   \
  inline void to_json(Json& nlohmann_json_j, const Type& nlohmann_json_t) {                         \
    NLOHMANN_JSON_EXPAND(NLOHMANN_JSON_PASTE(NLOHMANN_JSON_TO, __VA_ARGS__))                           \
  }                                                                                                    \
  inline void from_json(const Json& nlohmann_json_j, Type& nlohmann_json_t) {                       \
    NLOHMANN_JSON_EXPAND(NLOHMANN_JSON_PASTE(NLOHMANN_JSON_FROM, __VA_ARGS__))                         \
  }

ADVPR_JSON_FIELDS(DatasetRecord, name, reference_frames, query_frames, unit, unit_note, unit_label, tolerance)
ADVPR_JSON_FIELDS(RunIdentity, sweep_point, overrides, manifest_file, kind, manifest_hash, result_hash, inputs_hash, seed,
                  trials, threads, dataset, resolved_manifest)
// record.json's text (version, ABI, hardware threads and "complete": true added).
std::string recordJson(const RunRecord& r);

// The fields of a finished record.json that decide whether a run is done.
struct RecordStatus {
  std::string manifest_hash, result_hash, inputs_hash;
};
// nullopt when the folder holds no complete record (absent, unreadable, half-written).
std::optional<RecordStatus> finishedRecord(const std::filesystem::path& dir);

std::string hostName();
std::string utcTimestamp();

}  // namespace advpr
