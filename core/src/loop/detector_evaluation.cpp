#include "loop/detector_evaluation.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/hash.hpp>
#include <advpr/roc.hpp>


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
                                  const std::filesystem::path& results_dir,
                                  long long& scored, std::ostream* log) {
  // Thresholds come from the tuning half of the calibration split, which the
  // learned detectors did not train on (their training scores are overconfident).
  const auto calibration = splitFrames(m, in, Split::Tune), evaluation = splitFrames(m, in, Split::Evaluation);
  const auto& fractions = m.evaluation.fractions;
  std::string scores_csv = "descriptor,detector,attack,fraction,query,split,attacked,score\n";
  std::string roc_csv = "descriptor,detector,attack,fraction,threshold,fpr,tpr\n";
  std::string eval_csv = "descriptor,detector,attack,fraction,metric,value\n";
  std::string md = fmt::format(
      "## Detector evaluation -- {} ({} evaluation / {} threshold-tuning queries)\n\nAUC with its bootstrap 95% "
      "interval, PR-AUC (average precision) with its; TPR / FPR [FPR's Wilson 95% interval] measured on the "
      "evaluation split at the threshold chosen on the clean tuning half of the calibration split (held out from "
      "training) for each target FPR: the target should lie in the interval. Shares attacked pooled.\n\n"
      "Protocol: {}.\n\n| Descriptor | Detector | Attack | AUC [95% CI] | PR-AUC [95% CI] |",
      in.data().name, evaluation.size(), calibration.size(), protocolDescription(m));
  for (double f : m.evaluation.target_fpr) md += fmt::format(" TPR / FPR @ {:g}% |", 100 * f);
  md += "\n|---|---|---|---:|---:|";
  for (std::size_t k = 0; k < m.evaluation.target_fpr.size(); ++k) md += "---:|";
  md += "\n";
  std::string share_md = "\n### AUC by share attacked (all attacks pooled)\n\n| Descriptor | Detector |";
  for (double f : fractions) share_md += fmt::format(" {:.0f}% |", 100 * f);
  share_md += "\n|---|---|";
  for (std::size_t k = 0; k < fractions.size(); ++k) share_md += "---:|";
  share_md += "\n";
  ProgressBar bar(log, "detector evaluation");
  std::size_t done = 0;
  const std::size_t total = in.descriptors.size() * in.attacks.size() * fractions.size();

  for (std::size_t d = 0; d < in.descriptors.size(); ++d) {
    const std::string& dlabel = in.descriptors[d].label;
    ExampleBuilder builder(m, in, d, Split::Evaluation), tuning(m, in, d, Split::Tune);
    // Every example (an attacked image is a CNN pass) is built once and
    // scored by every detector: the detector loop is innermost.
    std::vector<const MethodFactory*> scored_methods;
    std::vector<std::unique_ptr<Detector>> detectors;
    for (const auto& method : methods)
      if (!method.detectors.empty()) {
        scored_methods.push_back(&method);
        detectors.push_back(method.detectors[d]->clone());
      }
    const std::size_t nd = detectors.size();
    // scores[k]: tuning clean, evaluation clean, and attacked by [attack][fraction].
    std::vector<std::vector<double>> tune_clean(nd), clean(nd);
    std::vector<std::vector<std::vector<std::vector<double>>>> attacked(
        nd, std::vector<std::vector<std::vector<double>>>(in.attacks.size(), std::vector<std::vector<double>>(fractions.size())));
    auto scoreAll = [&](ExampleBuilder& from, int i, const AttackEntry* attack, double fraction, Rng& rng, int trial,
                        auto&& store) {
      // Ground truth only for detectors that simulate; the example is the same for all.
      const DetectionInput& input = from.build(i, attack, fraction, rng, true);
      DetectionInput blind = input;
      blind.attacked.reset();
      blind.match_correct.reset();
      for (std::size_t k = 0; k < nd; ++k)
        store(k, scoreOf(*detectors[k], detectors[k]->usesGroundTruth() ? input : blind, m, trial, i));
    };
    for (int i : calibration) {
      Rng rng(0);
      scoreAll(tuning, i, nullptr, 0.0, rng, 0, [&](std::size_t k, double s) {
        tune_clean[k].push_back(s);
        scores_csv += fmt::format("{},{},clean,0,{},tune,0,{}\n", dlabel, scored_methods[k]->name, i, s);
      });
    }
    for (int i : evaluation) {
      Rng rng(0);
      scoreAll(builder, i, nullptr, 0.0, rng, 0, [&](std::size_t k, double s) {
        clean[k].push_back(s);
        scores_csv += fmt::format("{},{},clean,0,{},evaluation,0,{}\n", dlabel, scored_methods[k]->name, i, s);
      });
    }
    for (std::size_t a = 0; a < in.attacks.size(); ++a)
      for (std::size_t fi = 0; fi < fractions.size(); ++fi) {
        for (int i : evaluation) {
          // Attack content keyed by (attack, share, query): the same for every detector.
          const int trial = static_cast<int>(a * 1000 + fi + 1);
          Rng rng = Rng::forEvent(m.seed, static_cast<std::uint64_t>(trial), kStreamAttackContent, i);
          scoreAll(builder, i, &in.attacks[a], fractions[fi], rng, trial, [&](std::size_t k, double s) {
            attacked[k][a][fi].push_back(s);
            scores_csv += fmt::format("{},{},{},{},{},evaluation,1,{}\n", dlabel, scored_methods[k]->name,
                                      in.attacks[a].label, fractions[fi], i, s);
          });
          ++scored;
        }
        bar(++done, total);
      }

    for (std::size_t k = 0; k < nd; ++k) {
      const std::string& name = scored_methods[k]->name;
      std::vector<double> thresholds;
      for (double f : m.evaluation.target_fpr) thresholds.push_back(metrics::thresholdForFpr(tune_clean[k], f));
      // One group: its ROC, AUC and operating points.
      auto report = [&](const std::string& attack, const std::string& fraction, const Scores& s, bool table) {
        for (const auto& p : metrics::rocCurve(s.clean, s.attacked))
          roc_csv += fmt::format("{},{},{},{},{},{},{}\n", dlabel, name, attack, fraction, p.threshold, p.fpr, p.tpr);
        const std::uint64_t seed = Hasher().add(dlabel + name + attack + fraction).value() ^ m.seed;
        const double area = metrics::auc(s.clean, s.attacked);
        const auto [lo, hi] = metrics::aucInterval(s.clean, s.attacked, m.evaluation.bootstrap, seed);
        const double ap = metrics::averagePrecision(s.clean, s.attacked);
        const auto [ap_lo, ap_hi] =
            metrics::bootstrapInterval(s.clean, s.attacked, metrics::averagePrecision, m.evaluation.bootstrap, seed);
        const auto prefix = fmt::format("{},{},{},{},", dlabel, name, attack, fraction);
        eval_csv += fmt::format("{}auc,{}\n{}auc_low,{}\n{}auc_high,{}\n{}pr_auc,{}\n{}pr_auc_low,{}\n{}pr_auc_high,{}\n"
                                "{}clean_examples,{}\n{}attacked_examples,{}\n",
                                prefix, area, prefix, lo, prefix, hi, prefix, ap, prefix, ap_lo, prefix, ap_hi, prefix,
                                s.clean.size(), prefix, s.attacked.size());
        std::string cells;
        for (std::size_t t = 0; t < thresholds.size(); ++t) {
          const double target = m.evaluation.target_fpr[t];
          const double tpr = metrics::shareAbove(s.attacked, thresholds[t]), fpr = metrics::shareAbove(s.clean, thresholds[t]);
          // Wilson 95% intervals of the realised rates on the evaluation examples.
          const auto [tpr_lo, tpr_hi] = metrics::proportionInterval(tpr * s.attacked.size(), s.attacked.size());
          const auto [fpr_lo, fpr_hi] = metrics::proportionInterval(fpr * s.clean.size(), s.clean.size());
          eval_csv += fmt::format("{0}threshold@{1},{2}\n{0}tpr@{1},{3}\n{0}tpr_low@{1},{4}\n{0}tpr_high@{1},{5}\n"
                                  "{0}fpr@{1},{6}\n{0}fpr_low@{1},{7}\n{0}fpr_high@{1},{8}\n",
                                  prefix, target, thresholds[t], tpr, tpr_lo, tpr_hi, fpr, fpr_lo, fpr_hi);
          cells += fmt::format(" {} / {} [{}, {}] |", percent(tpr), percent(fpr), percent(fpr_lo), percent(fpr_hi));
        }
        if (table)
          md += fmt::format("| {} | {} | {} | {:.3f} [{:.3f}, {:.3f}] | {:.3f} [{:.3f}, {:.3f}] |{}\n", dlabel, name,
                            attack, area, lo, hi, ap, ap_lo, ap_hi, cells);
        return area;
      };
      Scores all{clean[k], {}};
      std::vector<Scores> by_fraction(fractions.size(), Scores{clean[k], {}});
      for (std::size_t a = 0; a < in.attacks.size(); ++a) {
        Scores pooled{clean[k], {}};
        for (std::size_t fi = 0; fi < fractions.size(); ++fi) {
          const auto& s = attacked[k][a][fi];
          report(in.attacks[a].label, fmt::format("{}", fractions[fi]), Scores{clean[k], s}, false);
          pooled.attacked.insert(pooled.attacked.end(), s.begin(), s.end());
          by_fraction[fi].attacked.insert(by_fraction[fi].attacked.end(), s.begin(), s.end());
        }
        report(in.attacks[a].label, "all", pooled, true);
        all.attacked.insert(all.attacked.end(), pooled.attacked.begin(), pooled.attacked.end());
      }
      share_md += fmt::format("| {} | {} |", dlabel, name);
      for (std::size_t fi = 0; fi < fractions.size(); ++fi)
        share_md += fmt::format(" {:.3f} |", report("all", fmt::format("{}", fractions[fi]), by_fraction[fi], false));
      share_md += "\n";
      report("all", "all", all, true);
    }
  }
  writeFileAtomic(results_dir / "detector_scores.csv", scores_csv);
  writeFileAtomic(results_dir / "roc.csv", roc_csv);
  writeFileAtomic(results_dir / "detector_evaluation.csv", eval_csv);
  md += share_md;
  writeFileAtomic(results_dir / "detector_evaluation.md", md);
  return md;
}

}  // namespace advpr
