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

struct AblationSample {
  int descriptor, group, fraction_index, trial, query;
  float error;
};
struct AblationResult {
  std::vector<std::string> descriptors, groups;
  std::vector<double> fractions;
  std::vector<AblationSample> samples;
  std::vector<std::size_t> job_samples;  // samples of each job, in order (to split a result by jobs)
};
// Writes ablation.csv and ablation_summary.csv; returns a Markdown summary.
std::string writeAblationResults(const std::filesystem::path& dir, const AblationResult& result,
                                 const std::string& unit, double tolerance);

}  // namespace advpr
