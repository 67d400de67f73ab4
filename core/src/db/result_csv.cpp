#include "db/result_csv.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>

#include <algorithm>
#include <sstream>

namespace advpr::db {

namespace fs = std::filesystem;

// A comma-separated file as rows of fields ("quoted, fields" and "" kept).
std::vector<std::vector<std::string>> readCsv(const fs::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(readFile(file));
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> fields(1);
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char ch = line[i];
      if (quoted && ch == '"' && i + 1 < line.size() && line[i + 1] == '"') fields.back() += '"', ++i;
      else if (ch == '"') quoted = !quoted;
      else if (ch == ',' && !quoted) fields.emplace_back();
      else fields.back() += ch;
    }
    rows.push_back(std::move(fields));
  }
  return rows;
}

std::optional<Table> readTable(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  auto rows = readCsv(file);
  if (rows.empty()) fail("{}: empty; the run that wrote it did not finish writing: run it again", file.string());
  Table t{rows.front(), {rows.begin() + 1, rows.end()}};
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    if (t.rows[r].size() != t.header.size())
      fail("{}:{}: {} fields, the header has {}", file.string(), r + 2, t.rows[r].size(), t.header.size());
  return t;
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char ch : s) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

}  // namespace advpr::db
