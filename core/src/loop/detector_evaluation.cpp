#include "loop/detector_evaluation.hpp"

#include "base/progress.hpp"

#include <advpr/hash.hpp>

namespace advpr {

namespace {

// One detector's scores on one descriptor.
struct DetectorScores {
  std::vector<double> tune_clean, clean;
  std::vector<std::vector<std::vector<double>>> attacked;  // [attack][fraction]
};

double scoreOf(Detector& detector, const DetectionInput& input, std::uint64_t seed, int trial, int query) {
  detector.reset();  // each example on its own: no history from the previous one
  Rng rng = Rng::forEvent(seed, static_cast<std::uint64_t>(trial), kStreamDetector, static_cast<std::uint64_t>(query));
  const double s = detector.detect(input, rng).score;
  if (!std::isfinite(s)) fail("a detector returned a non-finite score for query {}", query);
  return s;
}

// Builds every example of descriptor d once (an attacked image is a CNN
// pass) and scores it with every detector: the detector loop is innermost.
class DescriptorScoring {
 public:
  DescriptorScoring(const DetectorEvaluationInputs& in, std::size_t d, DetectorEvaluationResult& out)
      : in_(in), d_(d), out_(out), evaluation_(in.examples, *in.inputs, d, Split::Evaluation),
        tuning_(in.examples, *in.inputs, d, Split::Tune) {
    for (const auto& method : *in.methods)
      if (!method.detectors.empty()) detectors_.push_back(method.detectors[d]->clone());
    scores_.assign(detectors_.size(), DetectorScores{{}, {}, std::vector<std::vector<std::vector<double>>>(
        in.inputs->attacks.size(), std::vector<std::vector<double>>(in.fractions.size()))});
  }

  std::vector<DetectorScores> run(long long& scored, ProgressBar& bar, std::size_t& done, std::size_t total) {
    for (int i : in_.tuning_frames) scoreClean(tuning_, i, true);
    for (int i : in_.evaluation_frames) scoreClean(evaluation_, i, false);
    for (std::size_t a = 0; a < in_.inputs->attacks.size(); ++a)
      for (std::size_t fi = 0; fi < in_.fractions.size(); ++fi) {
        for (int i : in_.evaluation_frames) {
          // Attack content keyed by (attack, share, query): the same for every detector.
          const int trial = static_cast<int>(a * 1000 + fi + 1);
          Rng rng = Rng::forEvent(in_.seed, static_cast<std::uint64_t>(trial), kStreamAttackContent, i);
          score(evaluation_, i, &in_.inputs->attacks[a], in_.fractions[fi], rng, trial, [&](std::size_t k, double s) {
            scores_[k].attacked[a][fi].push_back(s);
            add(k, static_cast<int>(a), static_cast<int>(fi), i, false, s);
          });
          ++scored;
        }
        bar(++done, total);
      }
    return std::move(scores_);
  }

 private:
  void scoreClean(ExampleBuilder& from, int i, bool tune) {
    Rng rng(0);
    score(from, i, nullptr, 0.0, rng, 0, [&](std::size_t k, double s) {
      (tune ? scores_[k].tune_clean : scores_[k].clean).push_back(s);
      add(k, -1, -1, i, tune, s);
    });
  }
  template <typename Store>
  void score(ExampleBuilder& from, int i, const AttackEntry* attack, double fraction, Rng& rng, int trial, Store&& store) {
    // Ground truth only for detectors that simulate; the example is the same for all.
    const DetectionInput& input = from.build(i, attack, fraction, rng, true);
    DetectionInput blind = input;
    blind.attacked.reset();
    blind.match_correct.reset();
    for (std::size_t k = 0; k < detectors_.size(); ++k)
      store(k, scoreOf(*detectors_[k], detectors_[k]->usesGroundTruth() ? input : blind, in_.seed, trial, i));
  }
  void add(std::size_t k, int attack, int fraction, int query, bool tune, double s) {
    out_.scores.push_back({static_cast<std::int32_t>(d_), static_cast<std::int32_t>(k), attack, fraction, query,
                           tune ? 1 : 0, s});
  }

  const DetectorEvaluationInputs& in_;
  std::size_t d_;
  DetectorEvaluationResult& out_;
  ExampleBuilder evaluation_, tuning_;
  std::vector<std::unique_ptr<Detector>> detectors_;
  std::vector<DetectorScores> scores_;
};

// One group's ROC, AUC and PR-AUC with bootstrap intervals, and its
// operating points at the thresholds chosen on the tuning split.
DetectionGroup summarise(const DetectorEvaluationInputs& in, DetectionGroup g, const std::vector<double>& clean,
                         const std::vector<double>& attacked, const std::vector<double>& thresholds) {
  g.roc = metrics::rocCurve(clean, attacked);
  const std::uint64_t seed = Hasher().add(g.descriptor + g.detector + g.attack + g.fraction).value() ^ in.seed;
  g.auc = metrics::auc(clean, attacked);
  std::tie(g.auc_low, g.auc_high) = metrics::aucInterval(clean, attacked, in.bootstrap, seed);
  g.pr_auc = metrics::averagePrecision(clean, attacked);
  std::tie(g.pr_auc_low, g.pr_auc_high) =
      metrics::bootstrapInterval(clean, attacked, metrics::averagePrecision, in.bootstrap, seed);
  g.clean_examples = clean.size();
  g.attacked_examples = attacked.size();
  for (std::size_t t = 0; t < thresholds.size(); ++t) {
    OperatingPoint p{in.target_fpr[t], thresholds[t], metrics::shareAbove(attacked, thresholds[t]), 0, 0,
                     metrics::shareAbove(clean, thresholds[t]), 0, 0};
    // Wilson 95% intervals of the realised rates on the evaluation examples.
    std::tie(p.tpr_low, p.tpr_high) = metrics::proportionInterval(p.tpr * attacked.size(), attacked.size());
    std::tie(p.fpr_low, p.fpr_high) = metrics::proportionInterval(p.fpr * clean.size(), clean.size());
    g.points.push_back(p);
  }
  return g;
}

// A detector's groups: each attack at each share, each attack over all
// shares (a table row), all attacks at each share (the share table), and everything.
void addGroups(const DetectorEvaluationInputs& in, const std::string& descriptor, const std::string& detector,
               const DetectorScores& s, std::vector<DetectionGroup>& groups) {
  std::vector<double> thresholds;
  for (double f : in.target_fpr) thresholds.push_back(metrics::thresholdForFpr(s.tune_clean, f));
  auto add = [&](const std::string& attack, const std::string& fraction, const std::vector<double>& attacked,
                 bool table_row, bool share_row) {
    DetectionGroup g{descriptor, detector, attack, fraction, table_row, share_row};
    groups.push_back(summarise(in, std::move(g), s.clean, attacked, thresholds));
  };
  const auto& attacks = in.inputs->attacks;
  std::vector<double> all;
  std::vector<std::vector<double>> by_fraction(in.fractions.size());
  for (std::size_t a = 0; a < attacks.size(); ++a) {
    std::vector<double> pooled;
    for (std::size_t fi = 0; fi < in.fractions.size(); ++fi) {
      const auto& scores = s.attacked[a][fi];
      add(attacks[a].label, fmt::format("{}", in.fractions[fi]), scores, false, false);
      pooled.insert(pooled.end(), scores.begin(), scores.end());
      by_fraction[fi].insert(by_fraction[fi].end(), scores.begin(), scores.end());
    }
    add(attacks[a].label, "all", pooled, true, false);
    all.insert(all.end(), pooled.begin(), pooled.end());
  }
  for (std::size_t fi = 0; fi < in.fractions.size(); ++fi)
    add("all", fmt::format("{}", in.fractions[fi]), by_fraction[fi], false, true);
  add("all", "all", all, true, false);
}

}  // namespace

DetectorEvaluationResult evaluateDetectors(const DetectorEvaluationInputs& in, long long& scored, std::ostream* log) {
  DetectorEvaluationResult out;
  out.dataset = in.inputs->data().name;
  out.protocol = in.protocol;
  out.evaluation_queries = in.evaluation_frames.size();
  out.tuning_queries = in.tuning_frames.size();
  out.fractions = in.fractions;
  out.target_fpr = in.target_fpr;
  for (const auto& d : in.inputs->descriptors) out.descriptors.push_back(d.label);
  for (const auto& method : *in.methods)
    if (!method.detectors.empty()) out.detectors.push_back(method.name);
  for (const auto& a : in.inputs->attacks) out.attacks.push_back(a.label);
  ProgressBar bar(log, "detector evaluation");
  std::size_t done = 0;
  const std::size_t total = out.descriptors.size() * out.attacks.size() * in.fractions.size();
  for (std::size_t d = 0; d < out.descriptors.size(); ++d) {
    const auto scores = DescriptorScoring(in, d, out).run(scored, bar, done, total);
    for (std::size_t k = 0; k < scores.size(); ++k) addGroups(in, out.descriptors[d], out.detectors[k], scores[k], out.groups);
  }
  return out;
}

}  // namespace advpr
