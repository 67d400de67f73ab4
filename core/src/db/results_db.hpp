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

// How a result file's columns become a table's typed columns.
enum class Field {
  Text,    // as written
  Key,     // as written, never NULL (what a row is of: a metric's name)
  Number,  // REAL, NULL where undefined
  Share,   // REAL "share", NULL for "all" (pooled over every share)
  Integer,
  Metric,  // "detector_tpr:flat-noise" -> metric "detector_tpr", attack "flat-noise" (two columns)
};
// One table of result rows, read from one CSV file of each run. Each
// experiment kind declares its own (run/study.hpp Study::databaseTables);
// the database creates a table the first time it meets it, so a new kind
// needs no schema version.
struct ResultTable {
  std::string file;   // in the run's folder; absent: no rows
  std::string table;  // in the database
  std::string query;  // its name for `advpr db query`
  std::vector<std::pair<std::string, Field>> columns;  // CSV column -> its field, in the table's column order
  std::string study;  // the experiment kind whose runs must hold `file` (set by run/studies studyTables())
};
using ResultTables = std::vector<ResultTable>;

struct AddSummary {
  int added = 0;      // runs new to the database
  int unchanged = 0;  // runs it held already (same result_hash and inputs_hash)
  std::vector<std::string> skipped;  // folders that hold no finished run, with why
  std::vector<std::string> not_folders;  // paths given that are no folder at all (a typo): an error for `db add`
};
// Adds every finished run under each folder (a run's output folder, or a
// sweep's holding run000, ...): its identity and record, resolved manifest,
// sweep keys and the rows of each of `tables`. Idempotent; each run is one transaction.
AddSummary addRuns(const std::filesystem::path& database, const std::vector<std::filesystem::path>& folders,
                   const ResultTables& tables, std::ostream* log);

// `advpr db query`: one table of the database, joined with its runs, as CSV.
// table: "runs" or the query name of one of `tables`. Each filter is
// column=value (value: a,b,c for any of them); all must hold.
void query(const std::filesystem::path& database, const ResultTables& tables, const std::string& table,
           const std::vector<std::pair<std::string, std::string>>& filters, std::ostream& out);

}  // namespace advpr::db
