#include "detector_evaluation.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/hash.hpp>
#include <advpr/roc.hpp>

#include <map>

namespace advpr {

namespace {

struct Scores {
  std::vector<double> clean, attacked;
};

double scoreOf(Detector& detector, const DetectionInput& input, const Manifest& m, int trial, int query) {
  detector.reset();  // each example on its own: no history from the previous one
  Rng rng = Rng::forEvent(m.seed, static_cast<std::uint64_t>(trial), kStreamDetector, static_cast<std::uint64_t>(query));
  const double s = detector.detect(input, rng).score;
  if (!std::isfinite(s)) fail("a detector returned a non-finite score for query {}", query);
  return s;
}

std::string percent(double v) { return fmt::format("{:.1f}", 100 * v); }

}  // namespace

std::string runDetectorEvaluation(const Manifest& m, const RunInputs& in, const std::vector<MethodFactory>& methods,
                                  long long& scored, std::ostream* log) {
  const int nq = static_cast<int>(in.data.query.size());
  // Thresholds come from the tuning half of the calibration split, which the
  // learned detectors did not train on (their training scores are overconfident).
  const auto calibration = splitFrames(m, nq, Split::Tune), evaluation = splitFrames(m, nq, Split::Evaluation);
  const auto& fractions = m.evaluation.fractions;
  std::string scores_csv = "descriptor,detector,attack,fraction,query,split,attacked,score\n";
  std::string roc_csv = "descriptor,detector,attack,fraction,threshold,fpr,tpr\n";
  std::string eval_csv = "descriptor,detector,attack,fraction,metric,value\n";
  std::string md = fmt::format(
      "## Detector evaluation -- {} ({} evaluation / {} threshold-tuning queries)\n\nAUC with its bootstrap 95% "
      "interval; TPR / FPR measured on the evaluation split at the threshold chosen on the clean tuning "
      "half of the calibration split (held out from training) for each target FPR. Shares attacked pooled.\n\n| Descriptor | Detector | Attack | AUC [95% CI] |",
      in.data.name, evaluation.size(), calibration.size());
  for (double f : m.evaluation.target_fpr) md += fmt::format(" TPR / FPR @ {:.0f}% |", 100 * f);
  md += "\n|---|---|---|---:|";
  for (std::size_t k = 0; k < m.evaluation.target_fpr.size(); ++k) md += "---:|";
  md += "\n";
  std::string share_md = "\n### AUC by share attacked (all attacks pooled)\n\n| Descriptor | Detector |";
  for (double f : fractions) share_md += fmt::format(" {:.0f}% |", 100 * f);
  share_md += "\n|---|---|";
  for (std::size_t k = 0; k < fractions.size(); ++k) share_md += "---:|";
  share_md += "\n";
  ProgressBar bar(log, "detector evaluation");
  std::size_t done = 0, total = 0;
  for (const auto& method : methods) total += method.detectors.size();

  for (std::size_t d = 0; d < in.descriptors.size(); ++d) {
    const std::string& dlabel = in.descriptors[d].label;
    ExampleBuilder builder(m, in, d);
    for (const auto& method : methods) {
      if (method.detectors.empty()) continue;
      auto detector = method.detectors[d]->clone();
      const bool truth = detector->usesGroundTruth();
      // Clean scores: calibration (thresholds) and evaluation (FPR, ROC negatives).
      std::vector<double> calibration_clean;
      Scores all;
      for (int i : calibration) {
        Rng rng(0);
        calibration_clean.push_back(scoreOf(*detector, builder.build(i, nullptr, 0.0, rng, truth), m, 0, i));
      }
      std::vector<double> clean;
      for (int i : evaluation) {
        Rng rng(0);
        clean.push_back(scoreOf(*detector, builder.build(i, nullptr, 0.0, rng, truth), m, 0, i));
        scores_csv += fmt::format("{},{},clean,0,{},evaluation,0,{}\n", dlabel, method.name, i, clean.back());
      }
      all.clean = clean;
      std::map<double, Scores> by_fraction;
      std::vector<double> thresholds;
      for (double f : m.evaluation.target_fpr) thresholds.push_back(metrics::thresholdForFpr(calibration_clean, f));
      // One group: its ROC, AUC and operating points.
      auto report = [&](const std::string& attack, const std::string& fraction, const Scores& s, bool table) {
        const auto curve = metrics::rocCurve(s.clean, s.attacked);
        for (const auto& p : curve)
          roc_csv += fmt::format("{},{},{},{},{},{},{}\n", dlabel, method.name, attack, fraction, p.threshold, p.fpr, p.tpr);
        const double area = metrics::auc(s.clean, s.attacked);
        const auto [lo, hi] = metrics::aucInterval(s.clean, s.attacked, m.evaluation.bootstrap,
                                                   Hasher().add(dlabel + method.name + attack + fraction).value() ^ m.seed);
        const auto prefix = fmt::format("{},{},{},{},", dlabel, method.name, attack, fraction);
        eval_csv += fmt::format("{}auc,{}\n{}auc_low,{}\n{}auc_high,{}\n{}clean_examples,{}\n{}attacked_examples,{}\n",
                                prefix, area, prefix, lo, prefix, hi, prefix, s.clean.size(), prefix, s.attacked.size());
        std::string cells;
        for (std::size_t k = 0; k < thresholds.size(); ++k) {
          const double target = m.evaluation.target_fpr[k];
          const double tpr = metrics::shareAbove(s.attacked, thresholds[k]), fpr = metrics::shareAbove(s.clean, thresholds[k]);
          eval_csv += fmt::format("{}threshold@{},{}\n{}tpr@{},{}\n{}fpr@{},{}\n", prefix, target, thresholds[k], prefix,
                                  target, tpr, prefix, target, fpr);
          cells += fmt::format(" {} / {} |", percent(tpr), percent(fpr));
        }
        if (table)
          md += fmt::format("| {} | {} | {} | {:.3f} [{:.3f}, {:.3f}] |{}\n", dlabel, method.name, attack, area, lo, hi, cells);
        return area;
      };
      for (std::size_t a = 0; a < in.attacks.size(); ++a) {
        Scores pooled{clean, {}};
        for (std::size_t fi = 0; fi < fractions.size(); ++fi) {
          Scores s{clean, {}};
          for (int i : evaluation) {
            // Attack content keyed by (attack, share, query): the same for every detector.
            Rng rng = Rng::forEvent(m.seed, a * 1000 + fi + 1, kStreamAttackContent, i);
            const auto& input = builder.build(i, in.attacks[a].attack.get(), fractions[fi], rng, truth);
            s.attacked.push_back(scoreOf(*detector, input, m, static_cast<int>(a * 1000 + fi + 1), i));
            scores_csv += fmt::format("{},{},{},{},{},evaluation,1,{}\n", dlabel, method.name, in.attacks[a].label,
                                      fractions[fi], i, s.attacked.back());
            ++scored;
          }
          report(in.attacks[a].label, fmt::format("{}", fractions[fi]), s, false);
          pooled.attacked.insert(pooled.attacked.end(), s.attacked.begin(), s.attacked.end());
          auto& f = by_fraction[fractions[fi]];
          f.attacked.insert(f.attacked.end(), s.attacked.begin(), s.attacked.end());
        }
        report(in.attacks[a].label, "all", pooled, true);
        all.attacked.insert(all.attacked.end(), pooled.attacked.begin(), pooled.attacked.end());
      }
      share_md += fmt::format("| {} | {} |", dlabel, method.name);
      for (auto& [f, s] : by_fraction) {
        s.clean = clean;
        share_md += fmt::format(" {:.3f} |", report("all", fmt::format("{}", f), s, false));
      }
      share_md += "\n";
      report("all", "all", all, true);
      bar(++done, total);
    }
  }
  writeFileAtomic(m.output / "detector_scores.csv", scores_csv);
  writeFileAtomic(m.output / "roc.csv", roc_csv);
  writeFileAtomic(m.output / "detector_evaluation.csv", eval_csv);
  md += share_md;
  writeFileAtomic(m.output / "detector_evaluation.md", md);
  return md;
}

}  // namespace advpr
