// Result files: CSV in long (key/value) form, JSON and the paper's tables.
// Everything is written through writeFileAtomic; JSON through nlohmann-json.
#pragma once
#include "loop/ablation.hpp"
#include "loop/paradigm.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace advpr {

// Writes trials.csv, summary.csv, lov_curve.csv, table2.md/.csv, results.json.
// Returns the Table II text (Markdown).
// `unit_label` (the unit with its note) heads the table; cells carry `unit`.
// `protocol`, when set, says under the table where the detectors trained.
std::string writeParadigmResults(const std::filesystem::path& dir, const ParadigmResult& result,
                                 const std::string& unit, const std::string& dataset_name,
                                 const std::string& unit_label = "", const std::string& protocol = "");

// Writes ablation.csv and ablation_summary.csv; returns a Markdown summary.
std::string writeAblationResults(const std::filesystem::path& dir, const AblationResult& result,
                                 const std::string& unit, double tolerance);

// Renders the report of a results folder with tools/report.py; false (and a
// message on `log`) when Python/matplotlib are unavailable.
bool renderReport(const std::filesystem::path& results_dir, std::ostream& log);

// Runs a Python tool (share/advpr/tools/*.py) with `arguments` under
// $ADVPR_PYTHON (default /usr/bin/python3) as a child advpr waits for; a
// SIGINT/SIGTERM advpr receives meanwhile is passed on (SIGKILL 5 s later).
struct PythonToolRun {
  bool started = false;
  int exit_code = -1;
  int signal = 0;       // SIGINT/SIGTERM that ended it (forwarded, or the child's own), else 0
  std::string command;  // as a shell would write it, for messages
  std::string error;    // why it could not be started or waited for
};
PythonToolRun runPythonTool(const std::filesystem::path& script, const std::vector<std::string>& arguments);

}  // namespace advpr
