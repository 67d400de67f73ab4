#include "db/schema.hpp"

#include <advpr/error.hpp>

#include "db/results_db.hpp"

#include <set>

namespace advpr::db {

namespace {

const char* kSchemaName = "advpr-results-db";

// Version 1. One row per run; every number a row of a long table keyed by
// what it describes, so a new metric, attack or sweep key needs no new column.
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
CREATE TABLE metrics(run_id INTEGER NOT NULL REFERENCES runs, descriptor TEXT, method TEXT, metric TEXT NOT NULL,
  attack TEXT NOT NULL, value REAL);
CREATE TABLE trials(run_id INTEGER NOT NULL REFERENCES runs, descriptor TEXT, method TEXT, trial INTEGER NOT NULL,
  metric TEXT NOT NULL, attack TEXT NOT NULL, value REAL);
CREATE TABLE evaluation(run_id INTEGER NOT NULL REFERENCES runs, descriptor TEXT, detector TEXT, attack TEXT,
  share REAL, metric TEXT NOT NULL, value REAL);
CREATE TABLE ablation(run_id INTEGER NOT NULL REFERENCES runs, descriptor TEXT, attack TEXT, share REAL,
  metric TEXT NOT NULL, value REAL);
CREATE INDEX metrics_run ON metrics(run_id);
CREATE INDEX trials_run ON trials(run_id);
CREATE INDEX evaluation_run ON evaluation(run_id);
CREATE INDEX ablation_run ON ablation(run_id);
)";

}  // namespace

void openSchema(Connection& c) {
  std::set<std::string> tables;
  auto list = c.prepare("SELECT name FROM sqlite_master WHERE type = 'table'");
  while (list.step()) tables.insert(list.text(0));
  if (tables.empty()) {
    Transaction t(c);
    c.exec(kSchema);
    auto meta = c.prepare("INSERT INTO meta(key, value) VALUES (?, ?)");
    meta.bind(1, std::string("schema")).bind(2, fmt::format("{}/{}", kSchemaName, kSchemaVersion)).run();
    t.commit();
    return;
  }
  if (!tables.count("meta"))
    fail("'{}' is an SQLite database, but not an advpr results database (it has no meta table; tables: {}); "
         "point --db at another file", c.file().string(), fmt::join(tables, ", "));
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

}  // namespace advpr::db
