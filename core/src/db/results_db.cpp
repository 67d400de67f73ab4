#include "db/results_db.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>

#include "base/strict_number.hpp"
#include "db/result_csv.hpp"
#include "db/run_row.hpp"
#include "db/schema.hpp"
#include "db/sqlite.hpp"
#include "record/run_record.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

namespace advpr::db {

namespace fs = std::filesystem;

namespace {

// A stored number: finite values as REAL, anything else (nan, empty) as NULL.
void bindNumber(Statement& s, int i, const std::string& text, const fs::path& file) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    if (text != "nan" && text != "-nan" && !text.empty())
      fail("{}: '{}' is not a number", file.string(), text);
    s.bindNull(i);
  } else if (!std::isfinite(v)) {
    s.bindNull(i);
  } else {
    s.bind(i, v);
  }
}

// A whole number (a trial index): digits only, within int64 ("x" was stored as 0, "1e30" as 1).
void bindInteger(Statement& s, int i, const std::string& text, const fs::path& file, const std::string& column) {
  const auto v = strictWhole(text, static_cast<unsigned long long>(INT64_MAX));
  if (!v) fail("{}: column '{}' holds '{}', not a whole number from 0; the file is damaged -- rerun the study", file.string(), column, text);
  s.bind(i, static_cast<std::int64_t>(*v));
}

// A share attacked: a number, or "all" (pooled over every share), stored as NULL.
void bindShare(Statement& s, int i, const std::string& text, const fs::path& file) {
  if (text == "all") s.bindNull(i);
  else bindNumber(s, i, text, file);
}

// "detector_tpr:flat-noise" -> ("detector_tpr", "flat-noise").
std::pair<std::string, std::string> splitMetric(const std::string& metric) {
  const auto colon = metric.find(':');
  if (colon == std::string::npos) return {metric, ""};
  return {metric.substr(0, colon), metric.substr(colon + 1)};
}

// "a.b=4,c=[0.1, 0.2]" -> {a.b: 4, c: [0.1, 0.2]} (a value may hold commas, a key never does).
std::vector<std::pair<std::string, std::string>> sweepValues(const std::string& label) {
  std::vector<std::pair<std::string, std::string>> out;
  static const std::regex next_key(R"(,(?=[A-Za-z_][\w.\-]*=))");
  for (std::sregex_token_iterator it(label.begin(), label.end(), next_key, -1), end; it != end; ++it) {
    const std::string part = *it;
    const auto eq = part.find('=');
    if (eq != std::string::npos) out.emplace_back(part.substr(0, eq), part.substr(eq + 1));
  }
  return out;
}


// The finished runs under `folder`, or why there are none.
std::vector<fs::path> runsUnder(const fs::path& folder, std::string& why) {
  std::error_code ec;
  if (fs::exists(folder / "record.json", ec)) return {folder};
  if (!fs::is_directory(folder, ec)) {
    why = fs::exists(folder, ec) ? "a file, not a results folder" : "no such folder";
    return {};
  }
  std::vector<fs::path> runs;
  for (const auto& e : fs::directory_iterator(folder))
    if (e.is_directory() && fs::exists(e.path() / "record.json", ec)) runs.push_back(e.path());
  std::sort(runs.begin(), runs.end());
  if (runs.empty()) why = "no record.json here or in its subfolders: not an advpr results folder";
  return runs;
}

// The table's database columns for its CSV columns (a Metric is two; a fraction is the share).
std::vector<std::string> databaseColumns(const ResultTable& t) {
  std::vector<std::string> out{"run_id"};
  for (const auto& [name, field] : t.columns) {
    if (field == Field::Metric) out.insert(out.end(), {"metric", "attack"});
    else out.push_back(field == Field::Share ? "share" : name);
  }
  return out;
}


void insertRows(Connection& c, std::int64_t id, const fs::path& run, const ResultTable& t) {
  const fs::path file = run / t.file;
  const auto rows = readTable(file);
  if (!rows) return;
  const auto columns = databaseColumns(t);
  std::string marks;
  for (std::size_t i = 0; i < columns.size(); ++i) marks += i ? ",?" : "?";
  auto s = c.prepare(fmt::format("INSERT INTO {}({}) VALUES ({})", t.table, fmt::join(columns, ", "), marks));
  std::vector<int> at;
  for (const auto& [name, field] : t.columns) at.push_back(rows->column(name, file));
  for (const auto& row : rows->rows) {
    int i = 1;
    s.bind(i++, id);
    for (std::size_t k = 0; k < t.columns.size(); ++k) {
      const std::string& text = row[static_cast<std::size_t>(at[k])];
      switch (t.columns[k].second) {
        case Field::Text:
        case Field::Key: s.bind(i++, text); break;
        case Field::Number: bindNumber(s, i++, text, file); break;
        case Field::Share: bindShare(s, i++, text, file); break;
        case Field::Integer: bindInteger(s, i++, text, file, t.columns[k].first); break;
        case Field::Metric: {
          const auto [metric, attack] = splitMetric(text);
          s.bind(i++, metric).bind(i++, attack);
          break;
        }
      }
    }
    s.run();
  }
}

// Adds one run; false when the database holds it already.
bool addRun(Connection& c, const fs::path& run, const RunRow& row, const ResultTables& tables) {
  // The files of the run's own kind hold its results: a finished run without one would go in without a row.
  for (const auto& table : tables)
    if (table.study == row.kind && !fs::exists(run / table.file))
      fail("{}: record.json says the run finished, but its {} is missing; run its manifest again (advpr run "
           "MANIFEST --force) and add the folder then", run.string(), table.file);
  // Held already? Asked as the one writer: two adders that both asked first both inserted (UNIQUE failed).
  Transaction t(c);
  auto known = c.prepare("SELECT run_id FROM runs WHERE result_hash = ? AND inputs_hash = ?");
  known.bind(1, row.result_hash).bind(2, row.inputs_hash);
  if (known.step()) return false;
  auto insert = c.prepare(
      "INSERT INTO runs(result_hash, inputs_hash, manifest_hash, name, kind, folder, manifest_file, sweep_point, "
      "dataset, unit, seed, trials, git_hash, advpr_version, host, started, finished, seconds, resolved_manifest, "
      "record_json, added) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  std::error_code ec;
  insert.bind(1, row.result_hash).bind(2, row.inputs_hash).bind(3, row.manifest_hash).bind(4, row.name);
  insert.bind(5, row.kind).bind(6, fs::weakly_canonical(run, ec).string()).bind(7, row.manifest_file);
  insert.bind(8, row.sweep_point).bind(9, row.dataset).bind(10, row.unit).bind(11, row.seed).bind(12, row.trials);
  insert.bind(13, row.git_hash).bind(14, row.advpr_version).bind(15, row.host).bind(16, row.started);
  insert.bind(17, row.finished).bind(18, row.seconds).bind(19, row.resolved_manifest);
  insert.bind(20, row.record_json).bind(21, utcTimestamp());
  insert.run();
  const std::int64_t id = c.lastInsertId();

  auto sweep = c.prepare("INSERT INTO sweep_keys(run_id, key, value, number) VALUES (?,?,?,?)");
  for (const auto& [key, value] : sweepValues(row.sweep_point)) {
    sweep.bind(1, id).bind(2, key).bind(3, value);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (!value.empty() && end == value.c_str() + value.size() && std::isfinite(v)) sweep.bind(4, v);
    sweep.run();
  }
  for (const auto& table : tables) insertRows(c, id, run, table);
  t.commit();
  return true;
}

struct TableQuery {
  std::string select;
  std::vector<std::string> columns;  // what filters may name (besides sweep keys: names with a '.')
};
const std::vector<std::string> kRunFilters{"run_id", "name", "kind", "dataset", "host", "git_hash"};

// "runs", or a result table joined with its runs: every column but the value may be filtered on.
std::optional<TableQuery> tableQuery(const ResultTables& tables, const std::string& name) {
  if (name == "runs")
    return TableQuery{"SELECT r.run_id, r.name, r.kind, r.dataset, r.unit, r.seed, r.trials, r.sweep_point, r.git_hash, "
                      "r.host, r.finished, r.folder FROM runs r",
                      kRunFilters};
  for (const auto& t : tables) {
    if (t.query != name) continue;
    TableQuery q{"SELECT r.run_id, r.name, r.kind, r.dataset, r.sweep_point", {"run_id", "name", "kind", "dataset"}};
    const auto columns = databaseColumns(t);
    for (auto c = columns.begin() + 1; c != columns.end(); ++c) {
      q.select += ", x." + *c;
      if (*c != "value") q.columns.push_back(*c);
    }
    q.select += fmt::format(" FROM {} x JOIN runs r USING(run_id)", t.table);
    return q;
  }
  return std::nullopt;
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  if (out.empty()) out.emplace_back();
  return out;
}

}  // namespace

fs::path defaultDatabase() {
  if (const char* db = std::getenv("ADVPR_DB"); db && *db) return db;
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && *xdg) return fs::path(xdg) / "advpr" / "results.sqlite";
  const char* home = std::getenv("HOME");
  return fs::path(home ? home : ".") / ".local" / "share" / "advpr" / "results.sqlite";
}

AddSummary addRuns(const fs::path& database, const std::vector<fs::path>& folders, const ResultTables& tables,
                   std::ostream* log) {
  Connection c(database);
  openSchema(c, tables);
  AddSummary summary;
  for (const auto& folder : folders) {
    std::string why;
    const auto runs = runsUnder(folder, why);
    if (runs.empty()) (why == "no such folder" || why == "a file, not a results folder" ? summary.not_folders : summary.skipped)
                          .push_back(fmt::format("{}: {}", folder.string(), why));
    for (const auto& run : runs) {
      const fs::path record_file = run / "record.json";
      const RunRow row = parseRunRecord(readFile(record_file), record_file, fs::path(run).filename().string());
      if (!row.complete) {
        summary.skipped.push_back(fmt::format("{}: not finished (record.json says complete: false)", run.string()));
        continue;
      }
      const bool added = addRun(c, run, row, tables);
      ++(added ? summary.added : summary.unchanged);
      if (log) *log << fmt::format("  {} {}\n", added ? "added" : "held already", run.string());
    }
  }
  return summary;
}

void query(const fs::path& database, const ResultTables& tables, const std::string& table,
           const std::vector<std::pair<std::string, std::string>>& filters, std::ostream& out) {
  const auto it = tableQuery(tables, table);
  if (!it) {
    std::vector<std::string> names{"runs"};
    for (const auto& t : tables) names.push_back(t.query);
    fail("advpr db query: no table '{}'; one of {}", table, fmt::join(names, ", "));
  }
  std::error_code ec;
  if (!fs::exists(database, ec))
    fail("results database '{}' does not exist; `advpr db add RESULTS_FOLDER` makes it", database.string());
  Connection c(database);
  openSchema(c, tables);
  std::string sql = it->select;
  std::vector<std::string> binds;
  std::string where;
  for (const auto& [key, value] : filters) {
    const auto values = splitList(value);
    std::string marks;
    for (std::size_t i = 0; i < values.size(); ++i) marks += i ? ",?" : "?";
    const auto& columns = it->columns;
    if (key == "share" && value == "all") {  // pooled over every share: stored as NULL
      where += fmt::format("{}x.share IS NULL", where.empty() ? " WHERE " : " AND ");
      continue;
    }
    if (std::find(columns.begin(), columns.end(), key) != columns.end()) {
      const bool of_run = std::find(kRunFilters.begin(), kRunFilters.end(), key) != kRunFilters.end();
      where += fmt::format("{}{}.{} IN ({})", where.empty() ? " WHERE " : " AND ", of_run ? "r" : "x", key, marks);
    } else if (key.find('.') != std::string::npos) {
      where += fmt::format("{}EXISTS (SELECT 1 FROM sweep_keys k WHERE k.run_id = r.run_id AND k.key = ? AND k.value IN ({}))",
                           where.empty() ? " WHERE " : " AND ", marks);
      binds.push_back(key);
    } else {
      fail("advpr db query: '{}' is not a column of {} ({}) nor a swept key (a dotted manifest key, e.g. scenario.zones)",
           key, table, fmt::join(columns, ", "));
    }
    binds.insert(binds.end(), values.begin(), values.end());
  }
  auto s = c.prepare(sql + where + " ORDER BY r.run_id");
  for (std::size_t i = 0; i < binds.size(); ++i) s.bind(static_cast<int>(i + 1), binds[i]);
  for (int col = 0; col < s.columns(); ++col) out << (col ? "," : "") << s.columnName(col);
  out << "\n";
  while (s.step()) {
    for (int col = 0; col < s.columns(); ++col) {
      if (col) out << ",";
      if (s.isNull(col)) continue;
      // Numbers as written: the shortest text that reads back as the same double.
      if (s.type(col) == SQLITE_FLOAT) out << fmt::format("{}", s.real(col));
      else out << csvField(s.text(col));
    }
    out << "\n";
  }
}

}  // namespace advpr::db
