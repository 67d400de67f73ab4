#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/hash.hpp>
#include <advpr/metrics.hpp>
#include <advpr/results.hpp>

#include <cmath>
#include <map>

namespace advpr {

std::string Hasher::hex() const { return fmt::format("{:016x}", state_); }

std::string jsonEscape(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) out += fmt::format("\\u{:04x}", c);
        else out += c;
    }
  }
  return out + "\"";
}

std::string jsonNumber(double value) { return std::isfinite(value) ? fmt::format("{}", value) : "null"; }

namespace {

double property(const Properties& p, const std::string& key) {
  for (const auto& [k, v] : p)
    if (k == key) return v;
  fail("internal: no property '{}'", key);
}

// Pooled over all steps of all trials for errors; mean over trials otherwise.
Properties summarise(const CellResult& cell) {
  std::vector<double> errors(cell.errors.begin(), cell.errors.end());
  Properties out{{"mean_error", metrics::mean(errors)},
                 {"median_error", metrics::median(errors)},
                 {"max_error", metrics::max(errors)}};
  for (const auto& [key, unused] : cell.trials.front()) {
    if (key == "mean_error" || key == "median_error" || key == "max_error") continue;
    double sum = 0;
    for (const auto& t : cell.trials) sum += property(t, key);
    out.emplace_back(key, sum / cell.trials.size());
  }
  out.emplace_back("completed_share", 1.0 - property(out, "loss_of_vehicle"));
  return out;
}

std::string fixed(double v) { return fmt::format("{:.2f}", v); }

}  // namespace

std::string writeParadigmResults(const std::filesystem::path& dir, const ParadigmResult& r,
                                 const std::string& unit, const std::string& dataset_name) {
  std::string trials = "descriptor,method,trial,metric,value\n";
  std::string summary = "descriptor,method,metric,value\n";
  std::string lov = "descriptor,method,threshold,completed_share\n";
  std::string json = "{\n  \"unit\": " + jsonEscape(unit) + ",\n  \"cells\": [\n";
  std::vector<std::vector<Properties>> summaries(r.descriptors.size());
  std::vector<double> thresholds;
  for (int t = 0; t <= 100; ++t) thresholds.push_back(t / 100.0);

  for (std::size_t d = 0; d < r.descriptors.size(); ++d)
    for (std::size_t m = 0; m < r.methods.size(); ++m) {
      const auto& cell = r.cells[d][m];
      const auto prefix = r.descriptors[d] + "," + r.methods[m] + ",";
      std::vector<double> attacked_shares;
      json += fmt::format("    {{\"descriptor\": {}, \"method\": {}, \"trials\": [", jsonEscape(r.descriptors[d]),
                          jsonEscape(r.methods[m]));
      for (std::size_t t = 0; t < cell.trials.size(); ++t) {
        json += t ? ", {" : "{";
        bool first = true;
        for (const auto& [k, v] : cell.trials[t]) {
          trials += fmt::format("{}{},{},{}\n", prefix, t, k, v);
          json += fmt::format("{}{}: {}", first ? "" : ", ", jsonEscape(k), jsonNumber(v));
          first = false;
        }
        json += "}";
        attacked_shares.push_back(property(cell.trials[t], "attacked_share"));
      }
      summaries[d].push_back(summarise(cell));
      json += "], \"summary\": {";
      bool first = true;
      for (const auto& [k, v] : summaries[d].back()) {
        summary += fmt::format("{}{},{}\n", prefix, k, v);
        json += fmt::format("{}{}: {}", first ? "" : ", ", jsonEscape(k), jsonNumber(v));
        first = false;
      }
      json += (d + 1 == r.descriptors.size() && m + 1 == r.methods.size()) ? "}}\n" : "}},\n";
      const auto completed = metrics::completedShare(attacked_shares, thresholds);
      for (std::size_t i = 0; i < thresholds.size(); ++i)
        lov += fmt::format("{}{},{}\n", prefix, thresholds[i], completed[i]);
    }
  json += "  ]\n}\n";

  // Table II: rows descriptor x mean/median/max, one column per method.
  std::string md = fmt::format("## Table II layout -- {} (along-track error in {})\n\n| Descriptor | Error |", dataset_name, unit);
  std::string csv = "descriptor,statistic";
  for (const auto& m : r.methods) {
    md += " " + m + " |";
    csv += "," + m;
  }
  md += "\n|---|---|";
  for (std::size_t m = 0; m < r.methods.size(); ++m) md += "---:|";
  md += "\n";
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
  md += "\n| Descriptor | Share of steps (mean over trials) |";
  for (const auto& m : r.methods) md += " " + m + " |";
  md += "\n|---|---|";
  for (std::size_t m = 0; m < r.methods.size(); ++m) md += "---:|";
  md += "\n";
  const std::pair<const char*, const char*> shares[] = {{"attacked %", "attacked_share"},
                                                        {"unsafe state %", "unsafe_share"},
                                                        {"rejected %", "rejected_share"},
                                                        {"traverses completed %", "completed_share"},
                                                        {"Recall@1 %", "recall_at_1"}};
  for (std::size_t d = 0; d < r.descriptors.size(); ++d)
    for (const auto& [label, key] : shares) {
      md += fmt::format("| {} | {} |", label == shares[0].first ? r.descriptors[d] : "", label);
      for (std::size_t m = 0; m < r.methods.size(); ++m) md += fmt::format(" {:.1f} |", 100 * property(summaries[d][m], key));
      md += "\n";
    }

  writeFileAtomic(dir / "trials.csv", trials);
  writeFileAtomic(dir / "summary.csv", summary);
  writeFileAtomic(dir / "lov_curve.csv", lov);
  writeFileAtomic(dir / "results.json", json);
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
