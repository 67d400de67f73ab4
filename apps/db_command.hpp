// `advpr db`: the results database (core/src/db/results_db.hpp).
#pragma once
#include <filesystem>
#include <vector>

namespace advpr_cli {
int dbCommand(int argc, char** argv);
// Adds the finished runs among `folders` to the database (also `advpr run --db`), naming those skipped.
int addToDatabase(const std::filesystem::path& db, const std::vector<std::filesystem::path>& folders);
}
