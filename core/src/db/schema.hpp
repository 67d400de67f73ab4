// Internal to libadvpr_core: the results database's tables (SQL) and the
// check that a file holds them.
#pragma once
#include "db/results_db.hpp"
#include "db/sqlite.hpp"

namespace advpr::db {

// Opens (creating on first use) and checks that the file is this schema;
// fails naming the file and what to do when it is another database.
// Each of `tables` the file lacks is created (an experiment kind met for the first time).
void openSchema(Connection& c, const ResultTables& tables);
// A result table's CREATE TABLE and index.
std::string tableSql(const ResultTable& table);

}  // namespace advpr::db
