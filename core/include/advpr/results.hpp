// Result files: CSV in long (key/value) form, JSON and the paper's tables.
// Everything is written through writeFileAtomic; JSON through nlohmann-json.
#pragma once
#include <advpr/paradigm.hpp>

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

}  // namespace advpr
