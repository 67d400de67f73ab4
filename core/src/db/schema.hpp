// Internal to libadvpr_core: the results database's tables (SQL) and the
// check that a file holds them.
#pragma once
#include "db/sqlite.hpp"

namespace advpr::db {

// Opens (creating on first use) and checks that the file is this schema;
// fails naming the file and what to do when it is another database.
void openSchema(Connection& c);

}  // namespace advpr::db
