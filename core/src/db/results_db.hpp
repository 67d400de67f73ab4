// The results database (`advpr db`): finished runs from any number of
// studies in one SQLite file, so detectors, descriptors and data sets can be
// compared across them (docs/results-db.md has the schema). Results stay
// key/value (OMPL's benchmark records): a new metric is a new row, never a
// new column.
#pragma once
#include <filesystem>
#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace advpr::db {

// The schema this advpr writes and reads: meta('schema') = "advpr-results-db/1".
inline constexpr int kSchemaVersion = 1;

// $ADVPR_DB, else $XDG_DATA_HOME/advpr/results.sqlite, else ~/.local/share/advpr/results.sqlite.
std::filesystem::path defaultDatabase();

struct AddSummary {
  int added = 0;      // runs new to the database
  int unchanged = 0;  // runs it held already (same result_hash and inputs_hash)
  std::vector<std::string> skipped;  // folders that hold no finished run, with why
};
// Adds every finished run under each folder (a run's output folder, or a
// sweep's holding run000, ...): its identity and record, resolved manifest,
// sweep keys, summary metrics, per-trial values and detector evaluation.
// Idempotent; each run is one transaction.
AddSummary addRuns(const std::filesystem::path& database, const std::vector<std::filesystem::path>& folders,
                   std::ostream* log);

// `advpr db query`: one table of the database, joined with its runs, as CSV.
// table: runs, summary, trials or evaluation. Each filter is column=value
// (value: a,b,c for any of them); all must hold.
void query(const std::filesystem::path& database, const std::string& table,
           const std::vector<std::pair<std::string, std::string>>& filters, std::ostream& out);

// The columns of a table that filters may name.
std::vector<std::string> queryColumns(const std::string& table);

}  // namespace advpr::db
