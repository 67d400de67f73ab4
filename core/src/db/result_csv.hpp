// Internal to libadvpr_core: reading advpr's result CSV files (and quoting
// a field for the CSV the database query writes).
#pragma once
#include <advpr/error.hpp>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace advpr::db {

// A comma-separated file as rows of fields ("quoted, fields" and "" kept).
std::vector<std::vector<std::string>> readCsv(const std::filesystem::path& file);

// Rows of a results CSV by column name.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name, const std::filesystem::path& file) const {
    auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) fail("{}: no column '{}' (header: {})", file.string(), name, fmt::join(header, ","));
    return static_cast<int>(it - header.begin());
  }
};
// A missing file is nullopt; an empty one, or a row with the wrong number of fields, an error naming the line.
std::optional<Table> readTable(const std::filesystem::path& file);

// `s` as one CSV field, quoted when it holds a comma, a quote or a newline.
std::string csvField(const std::string& s);

}  // namespace advpr::db
