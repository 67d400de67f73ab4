#include "results/detector_evaluation_files.hpp"
#include "results/markdown.hpp"

#include <advpr/atomic_file.hpp>

#include <algorithm>

namespace advpr {

namespace {

std::string percent(double v) { return fmt::format("{:.1f}", 100 * v); }

std::string scoresCsv(const DetectorEvaluationResult& r) {
  std::string csv = "descriptor,detector,attack,fraction,query,split,attacked,score\n";
  for (const auto& s : r.scores) {
    const auto who = fmt::format("{},{},", r.descriptors.at(s.descriptor), r.detectors.at(s.detector));
    if (s.attack < 0)
      csv += fmt::format("{}clean,0,{},{},0,{}\n", who, s.query, s.tuning ? "tune" : "evaluation", s.score);
    else
      csv += fmt::format("{}{},{},{},evaluation,1,{}\n", who, r.attacks.at(s.attack), r.fractions.at(s.fraction),
                         s.query, s.score);
  }
  return csv;
}

std::string groupPrefix(const DetectionGroup& g) {
  return fmt::format("{},{},{},{},", g.descriptor, g.detector, g.attack, g.fraction);
}

std::string rocCsv(const DetectorEvaluationResult& r) {
  std::string csv = "descriptor,detector,attack,fraction,threshold,fpr,tpr\n";
  for (const auto& g : r.groups)
    for (const auto& p : g.roc) csv += fmt::format("{}{},{},{}\n", groupPrefix(g), p.threshold, p.fpr, p.tpr);
  return csv;
}

std::string evaluationCsv(const DetectorEvaluationResult& r) {
  std::string csv = "descriptor,detector,attack,fraction,metric,value\n";
  for (const auto& g : r.groups) {
    const auto prefix = groupPrefix(g);
    csv += fmt::format("{0}auc,{1}\n{0}auc_low,{2}\n{0}auc_high,{3}\n{0}pr_auc,{4}\n{0}pr_auc_low,{5}\n"
                       "{0}pr_auc_high,{6}\n{0}clean_examples,{7}\n{0}attacked_examples,{8}\n"
                       "{0}attacked_error,{9}\n{0}harmful_share,{10}\n",
                       prefix, g.auc, g.auc_low, g.auc_high, g.pr_auc, g.pr_auc_low, g.pr_auc_high, g.clean_examples,
                       g.attacked_examples, g.attacked_error, g.harmful_share);
    for (const auto& p : g.points)
      csv += fmt::format("{0}threshold@{1},{2}\n{0}tpr@{1},{3}\n{0}tpr_low@{1},{4}\n{0}tpr_high@{1},{5}\n"
                         "{0}fpr@{1},{6}\n{0}fpr_low@{1},{7}\n{0}fpr_high@{1},{8}\n",
                         prefix, p.target_fpr, p.threshold, p.tpr, p.tpr_low, p.tpr_high, p.fpr, p.fpr_low, p.fpr_high);
  }
  return csv;
}

std::string mainTable(const DetectorEvaluationResult& r) {
  std::string md = fmt::format(
      "## Detector evaluation -- {} ({} evaluation / {} threshold-tuning queries)\n\nAUC with its bootstrap 95% "
      "interval, PR-AUC (average precision) with its; TPR / FPR [FPR's Wilson 95% interval] measured on the "
      "evaluation split at the threshold chosen for each target FPR on clean threshold-tuning queries held out "
      "from training (which ones: Protocol): the target should lie in the interval. Shares attacked pooled.\n\n"
      "Protocol: {}.\n\n| Descriptor | Detector | Attack | AUC [95% CI] | PR-AUC [95% CI] |",
      r.dataset, r.evaluation_queries, r.tuning_queries, r.protocol);
  for (double f : r.target_fpr) md += fmt::format(" TPR / FPR @ {:g}% |", 100 * f);
  md += markdownRule(3, 2 + r.target_fpr.size());
  for (const auto& g : r.groups) {
    if (!g.table_row) continue;
    std::string cells;
    for (const auto& p : g.points)
      cells += fmt::format(" {} / {} [{}, {}] |", percent(p.tpr), percent(p.fpr), percent(p.fpr_low), percent(p.fpr_high));
    md += fmt::format("| {} | {} | {} | {:.3f} [{:.3f}, {:.3f}] | {:.3f} [{:.3f}, {:.3f}] |{}\n", g.descriptor,
                      g.detector, g.attack, g.auc, g.auc_low, g.auc_high, g.pr_auc, g.pr_auc_low, g.pr_auc_high, cells);
  }
  return md;
}

std::string shareTable(const DetectorEvaluationResult& r) {
  std::string md = "\n### AUC by share attacked (all attacks pooled)\n\n| Descriptor | Detector |";
  for (double f : r.fractions) md += fmt::format(" {:.0f}% |", 100 * f);
  md += markdownRule(2, r.fractions.size());
  for (const auto& descriptor : r.descriptors)
    for (const auto& detector : r.detectors) {
      md += fmt::format("| {} | {} |", descriptor, detector);
      for (const auto& g : r.groups)
        if (g.share_row && g.descriptor == descriptor && g.detector == detector) md += fmt::format(" {:.3f} |", g.auc);
      md += "\n";
    }
  return md;
}

// Each detector against its strongest oblivious attacker (the one with the
// largest mean error) and against each attacker that knows it, at the
// thresholds chosen on clean tuning data; "" when every attack is oblivious.
std::string adaptiveTable(const DetectorEvaluationResult& r) {
  const auto aware = [&](const std::string& attack) {
    const auto at = std::find(r.attacks.begin(), r.attacks.end(), attack);
    return at != r.attacks.end() && r.threat_models.at(static_cast<std::size_t>(at - r.attacks.begin())) != "oblivious";
  };
  if (std::none_of(r.attacks.begin(), r.attacks.end(), aware)) return "";
  std::string md = fmt::format(
      "\n### Against attackers that know the detector, at equal harm\n\nEach detector against its strongest "
      "oblivious attack (the largest mean error of its attacked examples, shares pooled) and against each "
      "detector-aware attack, which adapts to that detector alone (the robot's first step after a clean fix). "
      "Harm: mean |estimate - true position| ({}) and the share matched outside the tolerance. \"Equal harm\": "
      "whether the adaptive attack's mean error reaches the oblivious one's.\n\n"
      "| Descriptor | Detector | Attack | Threat model | Mean error | Harmful |",
      r.unit);
  for (double f : r.target_fpr) md += fmt::format(" TPR @ {:g}% FPR |", 100 * f);
  md += " Equal harm |" + markdownRule(5, 1 + r.target_fpr.size());
  const auto row = [&](const DetectionGroup& g, const std::string& threat, const std::string& verdict) {
    std::string cells;
    for (const auto& p : g.points) cells += fmt::format(" {} |", percent(p.tpr));
    return fmt::format("| {} | {} | {} | {} | {:.2f} | {}% |{} {} |\n", g.descriptor, g.detector, g.attack, threat,
                       g.attacked_error, percent(g.harmful_share), cells, verdict);
  };
  for (const auto& descriptor : r.descriptors)
    for (const auto& detector : r.detectors) {
      const DetectionGroup* strongest = nullptr;
      for (const auto& g : r.groups)
        if (g.table_row && g.attack != "all" && g.descriptor == descriptor && g.detector == detector &&
            !aware(g.attack) && (!strongest || g.attacked_error > strongest->attacked_error))
          strongest = &g;
      if (strongest) md += row(*strongest, "oblivious (strongest)", "-");
      for (const auto& g : r.groups)
        if (g.table_row && g.descriptor == descriptor && g.detector == detector && aware(g.attack)) {
          const auto k = static_cast<std::size_t>(std::find(r.attacks.begin(), r.attacks.end(), g.attack) - r.attacks.begin());
          const bool equal = !strongest || g.attacked_error >= strongest->attacked_error;
          md += row(g, r.threat_models[k], equal ? "yes" : fmt::format("no ({:.2f} < {:.2f})", g.attacked_error,
                                                                        strongest->attacked_error));
        }
    }
  return md;
}

}  // namespace

std::string writeDetectorEvaluation(const std::filesystem::path& dir, const DetectorEvaluationResult& r) {
  const std::string md = mainTable(r) + shareTable(r) + adaptiveTable(r);
  writeFileAtomic(dir / "detector_scores.csv", scoresCsv(r));
  writeFileAtomic(dir / "roc.csv", rocCsv(r));
  writeFileAtomic(dir / "detector_evaluation.csv", evaluationCsv(r));
  writeFileAtomic(dir / "detector_evaluation.md", md);
  return md;
}

}  // namespace advpr
