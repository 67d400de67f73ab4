#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/hash.hpp>

#include "loop/trial_metric.hpp"
#include "loop/trial_record.hpp"
#include "metrics/metrics.hpp"
#include "record/run_record.hpp"
#include "results/markdown.hpp"
#include "results/results.hpp"

#include <cmath>
#include <map>

#include <algorithm>
#include <limits>

namespace advpr {

namespace {

// Properties as a JSON object in their order; NaN and infinities have no JSON form: null.
Json propertiesJson(const Properties& p) {
  Json out = Json::object();
  for (const auto& [k, v] : p) out[k] = std::isfinite(v) ? Json(v) : Json(nullptr);
  return out;
}

}  // namespace


namespace {

double property(const Properties& p, const std::string& key) {
  for (const auto& [k, v] : p)
    if (k == key) return v;
  fail("internal: no property '{}'", key);
}

bool hasProperty(const Properties& p, const std::string& key) {
  for (const auto& [k, v] : p)
    if (k == key) return true;
  return false;
}

// Detection rates measured against ground truth, pooled over all trials
// (ratios of the per-trial means of the counts).
void addDetectionRates(Properties& out) {
  if (!hasProperty(out, "attacked_steps")) return;
  auto rate = [&](const std::string& flags, const std::string& steps) {
    const double n = property(out, steps);
    return n > 0 ? property(out, flags) / n : std::numeric_limits<double>::quiet_NaN();
  };
  Properties rates{{"detector_tpr", rate("flags_on_attacked", "attacked_steps")},
                   {"detector_fpr", rate("flags_on_clean", "clean_steps")}};
  if (hasProperty(out, "harmful_steps"))
    rates.insert(rates.end(), {{"detector_tpr_harmful", rate("flags_on_harmful", "harmful_steps")},
                               {"detector_tpr_harmless", rate("flags_on_harmless", "harmless_steps")},
                               {"detector_fpr_correct_match", rate("flags_on_clean_correct", "clean_correct_steps")},
                               {"detector_fpr_wrong_match", rate("flags_on_clean_wrong", "clean_wrong_steps")},
                               {"detection_delay", rate("detection_delay_sum", "detected_runs")},
                               {"attacked_runs_detected", rate("detected_runs", "attacked_runs")}});
  for (const auto& [k, v] : out)
    for (const NamedCounts& family : {kPerAttack, kPerStepClass})  // loop/trial_record.hpp
      if (k.rfind(family.flags, 0) == 0) {
        const std::string name = k.substr(std::string(family.flags).size());
        rates.emplace_back(family.rate + name, rate(k, family.steps + name));
      }
  out.insert(out.end(), rates.begin(), rates.end());
}

// Pooled over all steps of all trials for errors; mean over trials otherwise.
Properties summarise(const CellResult& cell) {
  std::vector<double> errors(cell.errors.begin(), cell.errors.end());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const bool none = errors.empty();  // every step excluded (rejected_estimate: exclude)
  Properties out{{"mean_error", none ? nan : metrics::mean(errors)},
                 {"median_error", none ? nan : metrics::median(errors)},
                 {"max_error", none ? nan : metrics::max(errors)}};
  for (const auto& [key, unused] : cell.trials.front()) {
    if (key == "mean_error" || key == "median_error" || key == "max_error") continue;
    double sum = 0;
    for (const auto& t : cell.trials) sum += property(t, key);
    out.emplace_back(key, sum / cell.trials.size());
  }
  out.emplace_back("completed_share", 1.0 - property(out, "loss_of_vehicle"));
  addDetectionRates(out);
  return out;
}

std::string fixed(double v) { return fmt::format("{:.2f}", v); }

}  // namespace

namespace {

// Each cell's summary over its trials, [descriptor][method].
using Summaries = std::vector<std::vector<Properties>>;

// trials.csv, summary.csv, lov_curve.csv and results.json: every trial's and
// every cell's properties in key/value form.
Summaries writeCellFiles(const std::filesystem::path& dir, const ParadigmResult& r, const std::string& unit) {
  std::string trials = "descriptor,method,trial,metric,value\n";
  std::string summary = "descriptor,method,metric,value\n";
  std::string lov = "descriptor,method,threshold,completed_share\n";
  Json cells = Json::array();
  Summaries summaries(r.descriptors.size());
  std::vector<double> thresholds;
  for (int t = 0; t <= 100; ++t) thresholds.push_back(t / 100.0);
  for (std::size_t d = 0; d < r.descriptors.size(); ++d)
    for (std::size_t m = 0; m < r.methods.size(); ++m) {
      const auto& cell = r.cells[d][m];
      const auto prefix = r.descriptors[d] + "," + r.methods[m] + ",";
      std::vector<double> attacked_shares;
      Json trial_list = Json::array();
      for (std::size_t t = 0; t < cell.trials.size(); ++t) {
        for (const auto& [k, v] : cell.trials[t]) trials += fmt::format("{}{},{},{}\n", prefix, t, k, v);
        trial_list.push_back(propertiesJson(cell.trials[t]));
        attacked_shares.push_back(property(cell.trials[t], "attacked_share"));
      }
      summaries[d].push_back(summarise(cell));
      for (const auto& [k, v] : summaries[d].back()) summary += fmt::format("{}{},{}\n", prefix, k, v);
      cells.push_back(Json{{"descriptor", r.descriptors[d]},
                           {"method", r.methods[m]},
                           {"trials", trial_list},
                           {"summary", propertiesJson(summaries[d].back())}});
      const auto completed = metrics::completedShare(attacked_shares, thresholds);
      for (std::size_t i = 0; i < thresholds.size(); ++i)
        lov += fmt::format("{}{},{}\n", prefix, thresholds[i], completed[i]);
    }
  writeFileAtomic(dir / "trials.csv", trials);
  writeFileAtomic(dir / "summary.csv", summary);
  writeFileAtomic(dir / "lov_curve.csv", lov);
  writeFileAtomic(dir / "results.json", Json{{"unit", unit}, {"cells", cells}}.dump(1) + "\n");
  return summaries;
}

bool simulated(const Summaries& summaries, std::size_t m) {
  return !summaries.empty() && hasProperty(summaries[0][m], "simulated") && property(summaries[0][m], "simulated") > 0;
}

// A method's column heading: a method whose detector or navigator reads ground truth is a simulation, marked.
std::vector<std::string> methodHeadings(const ParadigmResult& r, const Summaries& summaries) {
  std::vector<std::string> headings;
  for (std::size_t m = 0; m < r.methods.size(); ++m) headings.push_back(r.methods[m] + (simulated(summaries, m) ? " (sim.)" : ""));
  return headings;
}

// The rule under a table with two label columns and one per method.
std::string methodRule(const ParadigmResult& r) { return markdownRule(2, r.methods.size()); }

// Table II: rows descriptor x mean/median/max, one column per method; in Markdown and CSV.
std::pair<std::string, std::string> errorTable(const ParadigmResult& r, const Summaries& summaries, const std::string& unit,
                                               const std::string& dataset_name, const std::string& unit_label) {
  std::string md = fmt::format("## Table II layout -- {} (along-track error in {})\n\n| Descriptor | Error |", dataset_name,
                               unit_label.empty() ? unit : unit_label);
  std::string csv = "descriptor,statistic";
  for (const auto& h : methodHeadings(r, summaries)) md += " " + h + " |";
  for (const auto& m : r.methods) csv += "," + m;
  md += methodRule(r);
  csv += ",unit\n";
  const std::pair<const char*, const char*> rows[] = {{"Mean", "mean_error"}, {"Median", "median_error"}, {"Max", "max_error"}};
  for (std::size_t d = 0; d < r.descriptors.size(); ++d)
    for (const auto& [label, key] : rows) {
      md += fmt::format("| {} | {} |", label == rows[0].first ? r.descriptors[d] : "", label);
      csv += fmt::format("{},{}", r.descriptors[d], label);
      for (std::size_t m = 0; m < r.methods.size(); ++m) {
        const double v = property(summaries[d][m], key);
        md += fmt::format(" {} {} |", fixed(v), unit);
        csv += fmt::format(",{}", v);
      }
      md += "\n";
      csv += "," + unit + "\n";
    }
  if (!summaries.empty()) {
    csv += "all,simulated";
    for (std::size_t m = 0; m < r.methods.size(); ++m)
      csv += fmt::format(",{}", hasProperty(summaries[0][m], "simulated") ? property(summaries[0][m], "simulated") : 0.0);
    csv += ",\n";
  }
  return {md, csv};
}

// A share as a percentage cell; "-" where the cell has no such property or it is undefined.
std::string percentCell(const Properties& p, const std::string& key) {
  return hasProperty(p, key) && std::isfinite(property(p, key)) ? fmt::format(" {:.1f} |", 100 * property(p, key))
                                                                : std::string(" - |");
}

// A number cell (two decimals); "-" where the cell has no such property or it is undefined.
std::string numberCell(const Properties& p, const std::string& key) {
  return hasProperty(p, key) && std::isfinite(property(p, key)) ? fmt::format(" {:.2f} |", property(p, key))
                                                                : std::string(" - |");
}

// Shares of steps and the detectors' measured rates, per descriptor, one column per method.
std::string shareTable(const ParadigmResult& r, const Summaries& summaries) {
  std::string md = "\n| Descriptor | Share of steps (mean over trials) |";
  for (const auto& h : methodHeadings(r, summaries)) md += " " + h + " |";
  md += methodRule(r);
  const std::pair<const char*, const char*> shares[] = {{"attacked %", "attacked_share"},
                                                        {"unsafe state %", "unsafe_share"},
                                                        {"rejected %", "rejected_share"},
                                                        {"traverses completed %", "completed_share"},
                                                        {"Recall@1 %", "recall_at_1"}};
  const std::pair<const char*, const char*> detection[] = {{"excluded %", "excluded_share"},
                                                           {"detector TPR % (measured)", "detector_tpr"},
                                                           {"  TPR % on harmful attacks", "detector_tpr_harmful"},
                                                           {"  TPR % on harmless attacks", "detector_tpr_harmless"},
                                                           {"detector FPR % (measured)", "detector_fpr"},
                                                           {"  FPR % on correct clean matches", "detector_fpr_correct_match"},
                                                           {"  FPR % on wrong clean matches", "detector_fpr_wrong_match"},
                                                           {"attacked runs detected %", "attacked_runs_detected"}};
  for (std::size_t d = 0; d < r.descriptors.size(); ++d) {
    for (const auto& [label, key] : shares) {
      md += fmt::format("| {} | {} |", label == shares[0].first ? r.descriptors[d] : "", label);
      for (std::size_t m = 0; m < r.methods.size(); ++m) md += percentCell(summaries[d][m], key);
      md += "\n";
    }
    for (const auto& [label, key] : detection) {
      md += fmt::format("|  | {} |", label);
      for (std::size_t m = 0; m < r.methods.size(); ++m) md += percentCell(summaries[d][m], key);
      md += "\n";
    }
    md += "|  | detection delay (steps to the first flag of an attacked run) |";
    for (std::size_t m = 0; m < r.methods.size(); ++m) md += numberCell(summaries[d][m], "detection_delay");
    md += "\n";
    for (const auto& metric : trialMetrics()) {  // registered ones (loop/trial_metric.hpp) with a label
      if (metric.label.empty()) continue;
      md += fmt::format("|  | {} |", metric.label);
      for (std::size_t m = 0; m < r.methods.size(); ++m)
        md += metric.percent ? percentCell(summaries[d][m], metric.name) : numberCell(summaries[d][m], metric.name);
      md += "\n";
    }
  }
  return md;
}

// One row per property named `prefix`<row> (a rate per attack type, per
// class of steps), one column per method; "" when no cell has such a property.
std::string rateRowsTable(const ParadigmResult& r, const Summaries& summaries, const std::string& prefix,
                          const std::string& heading) {
  std::vector<std::string> keys;
  for (const auto& row : summaries)
    for (const auto& cell : row)
      for (const auto& [k, v] : cell)
        if (k.rfind(prefix, 0) == 0 && std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  if (keys.empty()) return "";
  std::string md = "\n| Descriptor | " + heading + " |";
  for (const auto& m : r.methods) md += " " + m + " |";
  md += methodRule(r);
  for (std::size_t d = 0; d < r.descriptors.size(); ++d)
    for (std::size_t a = 0; a < keys.size(); ++a) {
      md += fmt::format("| {} | {} |", a == 0 ? r.descriptors[d] : "", keys[a].substr(prefix.size()));
      for (std::size_t m = 0; m < r.methods.size(); ++m) md += percentCell(summaries[d][m], keys[a]);
      md += "\n";
    }
  return md;
}

}  // namespace

std::string writeParadigmResults(const std::filesystem::path& dir, const ParadigmResult& r,
                                 const std::string& unit, const std::string& dataset_name,
                                 const std::string& unit_label, const std::string& protocol) {
  const Summaries summaries = writeCellFiles(dir, r, unit);
  auto [md, csv] = errorTable(r, summaries, unit, dataset_name, unit_label);
  bool any_simulated = false;
  for (std::size_t m = 0; m < r.methods.size(); ++m) any_simulated = any_simulated || simulated(summaries, m);
  if (any_simulated)
    md += "\n(sim.): the method's detector or navigator reads ground truth -- a simulation, not a deployable method.\n";
  if (!protocol.empty()) md += fmt::format("\nDetector protocol: {}.\n", protocol);
  md += shareTable(r, summaries) + rateRowsTable(r, summaries, kPerAttack.rate, "Detector TPR % by attack") +
        rateRowsTable(r, summaries, kPerStepClass.rate,
                      "Flag rate % by step (match error in tolerances; place in a run of attacked steps)");
  writeFileAtomic(dir / "table2.csv", csv);
  writeFileAtomic(dir / "table2.md", md);
  return md;
}

std::string writeAblationResults(const std::filesystem::path& dir, const AblationResult& r,
                                 const std::string& unit, double tolerance) {
  std::string samples = "descriptor,attack,fraction,trial,query,error\n";
  std::map<std::tuple<int, int, int>, std::vector<double>> groups;
  for (const auto& s : r.samples) {
    // The clean group (index 0) is unattacked: its fraction is 0.
    const double fraction = s.group == 0 ? 0.0 : r.fractions[s.fraction_index];
    samples += fmt::format("{},{},{},{},{},{}\n", r.descriptors[s.descriptor], r.groups[s.group], fraction, s.trial,
                           s.query, s.error);
    groups[{s.descriptor, s.group, s.fraction_index}].push_back(s.error);
  }
  std::string summary = "descriptor,attack,fraction,metric,value\n";
  std::string md = fmt::format("| Descriptor | Attack | Fraction | Mean ({0}) | Median ({0}) | Max ({0}) | Recall@1 % |\n|---|---|---:|---:|---:|---:|---:|\n", unit);
  for (const auto& [key, errors] : groups) {
    const auto& [d, g, f] = key;
    const double fraction = g == 0 ? 0.0 : r.fractions[f];
    const auto prefix = fmt::format("{},{},{},", r.descriptors[d], r.groups[g], fraction);
    const double mean = metrics::mean(errors), median = metrics::median(errors), max = metrics::max(errors);
    const double recall = metrics::recallAt(errors, tolerance);
    summary += fmt::format("{}mean_error,{}\n{}median_error,{}\n{}max_error,{}\n{}recall_at_1,{}\n", prefix, mean,
                           prefix, median, prefix, max, prefix, recall);
    md += fmt::format("| {} | {} | {:.0f}% | {:.2f} | {:.2f} | {:.2f} | {:.1f} |\n", r.descriptors[d], r.groups[g],
                      100 * fraction, mean, median, max, 100 * recall);
  }
  writeFileAtomic(dir / "ablation.csv", samples);
  writeFileAtomic(dir / "ablation_summary.csv", summary);
  writeFileAtomic(dir / "ablation.md", md);
  return md;
}

}  // namespace advpr
