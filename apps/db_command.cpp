#include "db_command.hpp"

#include <advpr/error.hpp>
#include <advpr/interrupt.hpp>

#include "db/results_db.hpp"
#include "run/study.hpp"
#include "plugin/registry.hpp"
#include "results/results.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace advpr_cli {

namespace fs = std::filesystem;

namespace {

const char* kDbHelp = R"(usage: advpr db add RESULTS_FOLDER... [--db FILE]
       advpr db list [--db FILE]
       advpr db query [TABLE] [column=value ...] [--db FILE]
       advpr db report OUT.html [--db FILE]

The results database: finished runs of any number of studies in one SQLite
file (docs/results-db.md). FILE defaults to $ADVPR_DB, else
$XDG_DATA_HOME/advpr/results.sqlite (~/.local/share/advpr/results.sqlite).

  add      every finished run under each folder (a run's output folder, or a
           sweep's); a run the database holds already is left as it is.
           `advpr run MANIFEST --db[=FILE]` adds its runs as they finish.
  list     the runs it holds, as CSV
  query    one table as CSV: runs, summary (default), trials, evaluation or
           ablation, joined with its runs; filters are column=value (a,b: any
           of them) on its columns (descriptor, method, metric, attack,
           dataset, kind, name, detector, share, run_id, ...) or on a swept
           key (scenario.zones=4)
  report   a static comparison page from the database: a leaderboard of
           detectors across data sets, descriptors and attacks, Table II for
           every paradigm run, each linking to its run's report
)";

// Takes --db FILE / --db=FILE out of the arguments.
fs::path takeDatabase(std::vector<std::string>& args) {
  fs::path db = advpr::db::defaultDatabase();
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--db") {
      if (i + 1 >= args.size()) advpr::fail("--db needs a file, e.g. --db results.sqlite");
      db = args[i + 1];
      args.erase(args.begin() + static_cast<long>(i), args.begin() + static_cast<long>(i) + 2);
      --i;
    } else if (args[i].rfind("--db=", 0) == 0) {
      db = args[i].substr(5);
      args.erase(args.begin() + static_cast<long>(i));
      --i;
    }
  }
  return db;
}

// The page replaces only an earlier comparison page (or nothing): naming
// the database itself, or any other file, as OUT wrote HTML over it.
void checkReportTarget(const fs::path& db, const fs::path& out) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (fs::equivalent(out, db, ec))
    advpr::fail("advpr db report: '{}' is the results database itself; name a new page, e.g. comparison.html",
                out.string());
  static const std::string page = "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>advpr comparison</title>";
  std::ifstream in(out, std::ios::binary);
  std::string head(page.size(), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  if (!fs::is_regular_file(out, ec) || head != page)
    advpr::fail("advpr db report: '{}' exists and is not a comparison page advpr wrote; it is left as it is -- name "
                "a new page, or remove that file", out.string());
}

int report(const fs::path& db, const fs::path& out) {
  checkReportTarget(db, out);
  const fs::path script = advpr::installedFile(fs::path("share") / "advpr" / "tools" / "db_report.py");
  const advpr::PythonToolRun run = advpr::runPythonTool(script, {db.string(), out.string()});
  if (!run.error.empty()) advpr::fail("advpr db report: {}", run.error);
  if (run.signal) throw advpr::Interrupted(run.signal);
  if (run.exit_code != 0) advpr::fail("advpr db report: '{}' failed (its message is above)", run.command);
  std::cout << out.string() << "\n";
  return 0;
}

}  // namespace

int addToDatabase(const fs::path& db, const std::vector<fs::path>& folders) {
  const auto summary = advpr::db::addRuns(db, folders, advpr::studyTables(), &std::cerr);
  for (const auto& s : summary.skipped) std::cerr << "  skipped " << s << "\n";
  for (const auto& s : summary.not_folders) std::cerr << "advpr: error: " << s << "\n";
  std::cerr << fmt::format("{}: {} run{} added, {} held already\n", db.string(), summary.added,
                           summary.added == 1 ? "" : "s", summary.unchanged);
  // A folder without a finished run is named and passed over (a shard whose runs another process merges
  // has none to add); a path that is no folder at all is a mistake in the command: status 1.
  return summary.not_folders.empty() ? 0 : 1;
}

int dbCommand(int argc, char** argv) {
  std::vector<std::string> args(argv + 2, argv + argc);
  for (const auto& a : args)
    if (a == "--help" || a == "-h") return std::cout << kDbHelp, 0;
  if (args.empty()) return std::cout << kDbHelp, 2;
  const fs::path db = takeDatabase(args);
  const std::string sub = args.front();
  args.erase(args.begin());
  if (sub == "add") {
    if (args.empty()) advpr::fail("advpr db add: name at least one results folder");
    return addToDatabase(db, {args.begin(), args.end()});
  }
  if (sub == "list") {
    advpr::db::query(db, advpr::studyTables(), "runs", {}, std::cout);
    return 0;
  }
  if (sub == "query") {
    std::string table = "summary";
    if (!args.empty() && args.front().find('=') == std::string::npos) {
      table = args.front();
      args.erase(args.begin());
    }
    std::vector<std::pair<std::string, std::string>> filters;
    for (const auto& a : args) {
      const auto eq = a.find('=');
      if (eq == std::string::npos || eq == 0)
        advpr::fail("advpr db query: '{}' is not a filter; filters are column=value, e.g. method=aad_75", a);
      filters.emplace_back(a.substr(0, eq), a.substr(eq + 1));
    }
    advpr::db::query(db, advpr::studyTables(), table, filters, std::cout);
    return 0;
  }
  if (sub == "report") {
    if (args.size() != 1) advpr::fail("advpr db report: name the page to write, e.g. advpr db report comparison.html");
    std::error_code ec;
    if (!fs::exists(db, ec))
      advpr::fail("results database '{}' does not exist; `advpr db add RESULTS_FOLDER` makes it", db.string());
    return report(db, args.front());
  }
  std::cerr << fmt::format("advpr db: unknown subcommand '{}'\n\n{}", sub, kDbHelp);
  return 2;
}

}  // namespace advpr_cli
