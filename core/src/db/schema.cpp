#include "db/schema.hpp"

#include <advpr/error.hpp>

#include "db/results_db.hpp"

#include <regex>
#include <set>
#include <vector>

namespace advpr::db {

namespace {

const char* kSchemaName = "advpr-results-db";

// Version 1. One row per run; every number a row of a long table keyed by
// what it describes, so a new metric, attack or sweep key needs no new
// column. The result tables come from the experiment kinds (tableSql).
const char* kSchema = R"(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE runs(
  run_id INTEGER PRIMARY KEY,
  result_hash TEXT NOT NULL, inputs_hash TEXT NOT NULL, manifest_hash TEXT NOT NULL,
  name TEXT NOT NULL, kind TEXT NOT NULL, folder TEXT NOT NULL, manifest_file TEXT, sweep_point TEXT,
  dataset TEXT, unit TEXT, seed INTEGER, trials INTEGER,
  git_hash TEXT, advpr_version TEXT, host TEXT, started TEXT, finished TEXT, seconds REAL,
  resolved_manifest TEXT NOT NULL, record_json TEXT NOT NULL, added TEXT NOT NULL,
  UNIQUE(result_hash, inputs_hash));
CREATE TABLE sweep_keys(run_id INTEGER NOT NULL REFERENCES runs, key TEXT NOT NULL, value TEXT NOT NULL, number REAL,
  PRIMARY KEY(run_id, key));
)";

}  // namespace

std::string tableSql(const ResultTable& t) {
  // Names are spliced into SQL: a kind declares plain identifiers, never the kernel's own tables.
  static const std::regex identifier("[a-z_][a-z0-9_]*");
  auto check = [&](const std::string& name) {
    if (!std::regex_match(name, identifier)) fail("internal: result table {} names '{}', not an SQL identifier", t.table, name);
  };
  check(t.table);
  if (t.table == "meta" || t.table == "runs" || t.table == "sweep_keys")
    fail("internal: an experiment kind declares the database's own table '{}'", t.table);
  for (const auto& column : t.columns) check(column.first);
  std::vector<std::string> columns{"run_id INTEGER NOT NULL REFERENCES runs"};
  for (const auto& [name, field] : t.columns) {
    switch (field) {
      case Field::Text: columns.push_back(name + " TEXT"); break;
      case Field::Key: columns.push_back(name + " TEXT NOT NULL"); break;
      case Field::Number: columns.push_back(name + " REAL"); break;
      case Field::Share: columns.push_back("share REAL"); break;
      case Field::Integer: columns.push_back(name + " INTEGER NOT NULL"); break;
      case Field::Metric: columns.insert(columns.end(), {"metric TEXT NOT NULL", "attack TEXT NOT NULL"}); break;
    }
  }
  return fmt::format("CREATE TABLE IF NOT EXISTS {0}({1});\nCREATE INDEX IF NOT EXISTS {0}_run ON {0}(run_id);\n",
                     t.table, fmt::join(columns, ", "));
}

namespace {

std::set<std::string> tablesOf(Connection& c) {
  std::set<std::string> names;
  auto list = c.prepare("SELECT name FROM sqlite_master WHERE type = 'table'");
  while (list.step()) names.insert(list.text(0));
  return names;
}

// Refuses a file that is not an advpr results database of this schema.
void checkSchema(Connection& c, const std::set<std::string>& tables_before) {
  if (!tables_before.count("meta"))
    fail("'{}' is an SQLite database, but not an advpr results database (it has no meta table; tables: {}); "
         "point --db at another file", c.file().string(), fmt::join(tables_before, ", "));
  auto meta = c.prepare("SELECT value FROM meta WHERE key = 'schema'");
  const std::string schema = meta.step() ? meta.text(0) : "";
  const std::string ours = fmt::format("{}/{}", kSchemaName, kSchemaVersion);
  if (schema != ours) {
    if (schema.rfind(std::string(kSchemaName) + "/", 0) == 0)
      fail("results database '{}' has schema {}, this advpr reads {}; add the runs to a new file (--db), or use the "
           "advpr that wrote it", c.file().string(), schema, ours);
    fail("'{}' is an SQLite database, but not an advpr results database (meta 'schema' is '{}'); point --db at another "
         "file", c.file().string(), schema);
  }
}

}  // namespace

void openSchema(Connection& c, const ResultTables& tables) {
  auto complete = [&](const std::set<std::string>& names) {
    if (names.empty()) return false;
    for (const auto& table : tables)
      if (!names.count(table.table)) return false;
    return true;
  };
  std::set<std::string> tables_before = tablesOf(c);
  if (complete(tables_before)) {  // nothing to create: read only (a query on a read-only file works)
    checkSchema(c, tables_before);
    return;
  }
  // Something to create: look again as the one writer. Adders racing on a new file each saw it empty and
  // both created the schema (issue 41, finding 10: 6 of 60 concurrent adds failed).
  Transaction t(c);
  tables_before = tablesOf(c);
  if (tables_before.empty()) {
    c.exec(kSchema);
    for (const auto& table : tables) c.exec(tableSql(table));
    auto meta = c.prepare("INSERT INTO meta(key, value) VALUES (?, ?)");
    meta.bind(1, std::string("schema")).bind(2, fmt::format("{}/{}", kSchemaName, kSchemaVersion)).run();
    t.commit();
    return;
  }
  checkSchema(c, tables_before);
  for (const auto& table : tables)  // a kind met for the first time (tables are only ever added)
    if (!tables_before.count(table.table)) c.exec(tableSql(table));
  t.commit();
}

}  // namespace advpr::db
