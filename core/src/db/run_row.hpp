// Internal to libadvpr_core: a finished run's record.json as the results
// database stores it (its `runs` row), each field of its type, or a clear
// error naming the file and the key -- a record edited by hand, truncated or
// written by something else never reaches SQLite as a silently wrong value.
// Fuzzed (fuzz/fuzz_db_record.cpp).
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>

namespace advpr::db {

struct RunRow {
  bool complete = false;  // record.json's `complete`; an unfinished run's other fields are not read
  std::string result_hash, inputs_hash, manifest_hash, resolved_manifest;  // required, non-empty
  std::string name;  // the resolved manifest's `name:` line, else the run folder's name
  std::string kind, manifest_file, sweep_point, git_hash, advpr_version, host, started, finished;
  std::string dataset, unit;  // dataset.name, dataset.unit
  std::int64_t seed = 0, trials = 0;
  double seconds = 0.0;
  std::string record_json;  // the whole record, as the database keeps it
};

// `text` is the content of `file`; `folder_name` names the run where the manifest gives no name.
RunRow parseRunRecord(const std::string& text, const std::filesystem::path& file, const std::string& folder_name);

}  // namespace advpr::db
