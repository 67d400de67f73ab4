#include "loop/detector_evaluation.hpp"

#include "base/progress.hpp"

#include <advpr/hash.hpp>

#include <algorithm>
#include <tuple>

namespace advpr {

namespace {

// One detector's scores on one descriptor.
struct DetectorScores {
  std::vector<double> tune_clean, clean;
  std::vector<std::vector<std::vector<double>>> attacked;        // [attack][fraction]
  std::vector<std::vector<std::vector<double>>> attacked_error;  // each attacked example's localisation error
};

// One example to score: a frame of a split, clean (attack < 0) or attacked.
struct ExampleSpec {
  int frame = 0, attack = -1, fraction = -1;
  bool tune = false;
  std::size_t slot = 0;  // its place in DetectorScores (the canonical order the bootstrap reads)
  int detector = -1;     // a detector-aware attack's example is made against (and scored by) this detector alone
};

// An example built and kept (the builder's buffers are reused by the next
// build): the detector input points into it only while it is scored.
struct BuiltExample {
  const ExampleSpec* spec = nullptr;
  std::vector<float> query, distances;
  cv::Mat image;
  DetectionInput input;
  double error = 0;  // |estimate - true position|: the attack's harm
  DetectionInput view() {
    DetectionInput in = input;
    in.query = query.data();
    in.distances = distances.empty() ? nullptr : distances.data();
    in.image = image.empty() ? nullptr : &image;
    return in;
  }
};

// Builds every example of descriptor d (an attacked image is a CNN pass) and
// scores it with every detector, one detector over a whole block at a time. Nothing
// about the order or timing of calls says which examples are attacked
// (docs/detectors.md, "What a plugin can draw"): the examples -- tuning and
// evaluation, clean and attacked -- are scored in one order shuffled under
// the run's sealed key, each block of them built before any of it is scored
// (all at once in feature space; in image space blocks of at most
// kBlockBytes), and every detector call gets step 0 or 1 and a generator
// keyed by its place in that order.
class DescriptorScoring {
 public:
  static constexpr std::size_t kBlockBytes = std::size_t{512} << 20;

  DescriptorScoring(const DetectorEvaluationInputs& in, std::size_t d, DetectorEvaluationResult& out)
      : in_(in), d_(d), out_(out), evaluation_(in.examples, *in.inputs, d, Split::Evaluation),
        tuning_(in.examples, *in.inputs, d, Split::Tune) {
    for (const auto& method : *in.methods)
      if (!method.detectors.empty()) {
        detectors_.push_back(method.detectors[d]->clone());
        methods_.push_back(&method);
      }
    const std::size_t attacks = in.inputs->attacks.size(), fractions = in.fractions.size();
    const std::vector<std::vector<std::vector<double>>> per_example(
        attacks, std::vector<std::vector<double>>(fractions, std::vector<double>(in.evaluation_frames.size())));
    scores_.assign(detectors_.size(), DetectorScores{std::vector<double>(in.tuning_frames.size()),
                                                     std::vector<double>(in.evaluation_frames.size()), per_example,
                                                     per_example});
    for (std::size_t k = 0; k < in.tuning_frames.size(); ++k) specs_.push_back({in.tuning_frames[k], -1, -1, true, k});
    for (std::size_t k = 0; k < in.evaluation_frames.size(); ++k)
      specs_.push_back({in.evaluation_frames[k], -1, -1, false, k});
    for (std::size_t a = 0; a < attacks; ++a) {
      // An oblivious attack's example is scored by every detector; a detector-aware one is made per detector.
      const int against = in.inputs->attacks[a].attack->detectorAware() ? static_cast<int>(detectors_.size()) : 0;
      for (int j = against ? 0 : -1; j < against; ++j)
        for (std::size_t fi = 0; fi < fractions; ++fi)
          for (std::size_t k = 0; k < in.evaluation_frames.size(); ++k)
            specs_.push_back({in.evaluation_frames[k], static_cast<int>(a), static_cast<int>(fi), false, k, j});
    }
    order_.resize(specs_.size());
    for (std::size_t k = 0; k < order_.size(); ++k) order_[k] = k;
    Rng shuffle = Rng::forEvent(in.truth_key, d, kStreamEvaluationOrder, 0);
    for (std::size_t k = order_.size(); k > 1; --k) std::swap(order_[k - 1], order_[shuffle.below(k)]);
  }

  std::size_t examples() const { return specs_.size(); }

  std::vector<DetectorScores> run(long long& scored, ProgressBar& bar, std::size_t& done, std::size_t total) {
    const std::size_t per_block = blockSize();
    for (std::size_t begin = 0; begin < order_.size(); begin += per_block) {
      const std::size_t end = std::min(order_.size(), begin + per_block);
      std::vector<BuiltExample> block;
      block.reserve(end - begin);
      for (std::size_t k = begin; k < end; ++k) {
        block.push_back(build(specs_[order_[k]]));
        if (specs_[order_[k]].attack >= 0) ++scored;
      }
      // Each detector scores the whole block before the next one starts: the time between a detector's
      // calls holds no other detector's work (its cost on an example told call_timing the verdict).
      for (std::size_t j = 0; j < detectors_.size(); ++j)
        for (std::size_t k = begin; k < end; ++k) score(block[k - begin], k, j);
      done += end - begin;
      bar(done, total);
    }
    return std::move(scores_);
  }

 private:
  // Examples per block: every one where they fit in kBlockBytes.
  std::size_t blockSize() const {
    const auto& desc = in_.inputs->descriptors.at(d_);
    std::size_t bytes = sizeof(float) * static_cast<std::size_t>(desc.query.cols() + desc.reference.rows());
    if (const ImageData* images = in_.inputs->imageData(); images && !images->query.empty())
      bytes += images->query.front().total() * images->query.front().elemSize();
    return std::max<std::size_t>(1, kBlockBytes / std::max<std::size_t>(1, bytes));
  }

  BuiltExample build(const ExampleSpec& spec) {
    ExampleBuilder& from = spec.tune ? tuning_ : evaluation_;
    const AttackEntry* attack = spec.attack >= 0 ? &in_.inputs->attacks[static_cast<std::size_t>(spec.attack)] : nullptr;
    // Attack content keyed by (attack, share, query) under the sealed key: the same for every detector.
    Rng rng = Rng::forEvent(in_.truth_key, static_cast<std::uint64_t>(spec.attack * 1000 + spec.fraction + 2),
                            kStreamAttackContent, static_cast<std::uint64_t>(spec.frame));
    const double fraction = attack ? in_.fractions[static_cast<std::size_t>(spec.fraction)] : 0.0;
    std::optional<ProbedDetector> target;
    if (spec.detector >= 0) {
      const auto j = static_cast<std::size_t>(spec.detector);
      target = ProbedDetector{detectors_[j].get(), methods_[j]->detector_origin.plugin, &methods_[j]->detector_params};
    }
    const DetectionInput& input = from.build(spec.frame, attack, fraction, rng, true, target ? &*target : nullptr);
    BuiltExample e;
    e.spec = &spec;
    e.input = input;
    if (!spec.tune) e.error = std::abs(input.matched_position - in_.inputs->data().query_position.at(spec.frame));
    e.query.assign(input.query, input.query + input.dim);
    if (input.distances) e.distances.assign(input.distances, input.distances + input.reference_count);
    if (input.image) input.image->copyTo(e.image);
    return e;
  }

  // Scores one example (the k-th of the shuffled order) with every detector.
  void score(BuiltExample& e, std::size_t k, std::size_t j) {
    const ExampleSpec& spec = *e.spec;
    if (spec.detector >= 0 && j != static_cast<std::size_t>(spec.detector)) return;
    // Ground truth only for detectors that simulate; the example is the same for all.
    const DetectionInput input = e.view();
    DetectionInput blind = input;
    blind.attacked.reset();
    blind.match_correct.reset();
    Detector& detector = *detectors_[j];
    detector.reset();  // each example on its own: no history from the previous one
    Rng rng = Rng::forEvent(in_.plugin_key, 0, kStreamDetector, static_cast<std::uint64_t>(k));
    const double s = detector.detect(detector.usesGroundTruth() ? input : blind, rng).score;
    if (!std::isfinite(s)) fail("a detector returned a non-finite score for query {}", spec.frame);
    auto& into = scores_[j];
    const auto a = static_cast<std::size_t>(spec.attack), fi = static_cast<std::size_t>(spec.fraction);
    (spec.attack >= 0 ? into.attacked[a][fi] : spec.tune ? into.tune_clean : into.clean)[spec.slot] = s;
    if (spec.attack >= 0) into.attacked_error[a][fi][spec.slot] = e.error;
    out_.scores.push_back({static_cast<std::int32_t>(d_), static_cast<std::int32_t>(j), spec.attack, spec.fraction,
                           spec.frame, spec.tune ? 1 : 0, s});
  }

  const DetectorEvaluationInputs& in_;
  std::size_t d_;
  DetectorEvaluationResult& out_;
  ExampleBuilder evaluation_, tuning_;
  std::vector<std::unique_ptr<Detector>> detectors_;
  std::vector<const MethodFactory*> methods_;  // each detector's method (a white-box attacker reads its detector)
  std::vector<DetectorScores> scores_;
  std::vector<ExampleSpec> specs_;
  std::vector<std::size_t> order_;
};

// The scores in the files' order: per descriptor and detector, tuning first,
// then clean, then each attack and share, each by query (not the order they
// were scored in, which is shuffled).
void sortScores(std::vector<DetectorScore>& scores) {
  std::stable_sort(scores.begin(), scores.end(), [](const DetectorScore& a, const DetectorScore& b) {
    return std::make_tuple(a.descriptor, a.detector, -a.tuning, a.attack, a.fraction, a.query) <
           std::make_tuple(b.descriptor, b.detector, -b.tuning, b.attack, b.fraction, b.query);
  });
}

// One group's ROC, AUC and PR-AUC with bootstrap intervals, and its
// operating points at the thresholds chosen on the tuning split.
DetectionGroup summarise(const DetectorEvaluationInputs& in, DetectionGroup g, const std::vector<double>& clean,
                         const std::vector<double>& attacked, const std::vector<double>& errors,
                         const std::vector<double>& thresholds) {
  g.roc = metrics::rocCurve(clean, attacked);
  double harmful = 0;
  for (double e : errors) {
    g.attacked_error += e / static_cast<double>(errors.size());
    harmful += e > in.examples.tolerance ? 1 : 0;
  }
  g.harmful_share = harmful / static_cast<double>(errors.size());
  const std::uint64_t seed = Hasher().add(g.descriptor + g.detector + g.attack + g.fraction).value() ^ in.seed;
  g.auc = metrics::auc(clean, attacked);
  g.pr_auc = metrics::averagePrecision(clean, attacked);
  // One set of resamples for both intervals (each as its own bootstrap with this seed would give).
  const auto intervals =
      metrics::bootstrapIntervals(clean, attacked, {metrics::aucOf, metrics::averagePrecisionOf}, in.bootstrap, seed);
  std::tie(g.auc_low, g.auc_high) = intervals[0];
  std::tie(g.pr_auc_low, g.pr_auc_high) = intervals[1];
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
               const DetectorScores& s, const std::vector<double>& threshold_scores, std::vector<DetectionGroup>& groups) {
  std::vector<double> thresholds;
  for (double f : in.target_fpr) thresholds.push_back(metrics::thresholdForFpr(threshold_scores, f));
  // Attacked examples' scores and errors, pooled side by side.
  struct Pool {
    std::vector<double> scores, errors;
    void add(const std::vector<double>& s, const std::vector<double>& e) {
      scores.insert(scores.end(), s.begin(), s.end());
      errors.insert(errors.end(), e.begin(), e.end());
    }
  };
  auto add = [&](const std::string& attack, const std::string& fraction, const Pool& pool, bool table_row,
                 bool share_row) {
    DetectionGroup g{descriptor, detector, attack, fraction, table_row, share_row};
    groups.push_back(summarise(in, std::move(g), s.clean, pool.scores, pool.errors, thresholds));
  };
  const auto& attacks = in.inputs->attacks;
  Pool all;
  std::vector<Pool> by_fraction(in.fractions.size());
  for (std::size_t a = 0; a < attacks.size(); ++a) {
    Pool pooled;
    for (std::size_t fi = 0; fi < in.fractions.size(); ++fi) {
      const Pool one{s.attacked[a][fi], s.attacked_error[a][fi]};
      add(attacks[a].label, fmt::format("{}", in.fractions[fi]), one, false, false);
      pooled.add(one.scores, one.errors);
      by_fraction[fi].add(one.scores, one.errors);
    }
    add(attacks[a].label, "all", pooled, true, false);
    all.add(pooled.scores, pooled.errors);
  }
  for (std::size_t fi = 0; fi < in.fractions.size(); ++fi)
    add("all", fmt::format("{}", in.fractions[fi]), by_fraction[fi], false, true);
  add("all", "all", all, true, false);
}

// The clean scores thresholds are chosen on: the tuning split's (its first
// threshold_queries, in route order), or those of the environments a
// detector trained in (evaluation.thresholds: environments).
std::vector<double> thresholdScores(const DetectorEvaluationInputs& in, const MethodFactory& method, std::size_t d,
                                    const std::vector<double>& tune_clean) {
  if (in.thresholds_from_environments) {
    const auto* learned = dynamic_cast<const LearnedDetector*>(method.detectors[d].get());
    std::vector<double> scores = learned ? learned->environmentTuningScores() : std::vector<double>{};
    if (scores.empty())
      fail("method '{}': evaluation.thresholds: environments takes thresholds from the environments its detector "
           "trained in, but it {}; give the manifest calibration.environments and learned detectors only, or "
           "thresholds: tuning", method.name, learned ? "was not trained elsewhere" : "learns nothing");
    return scores;
  }
  if (in.threshold_queries > 0 && static_cast<std::size_t>(in.threshold_queries) < tune_clean.size())
    return {tune_clean.begin(), tune_clean.begin() + in.threshold_queries};
  return tune_clean;
}

}  // namespace

DetectorEvaluationResult evaluateDetectors(const DetectorEvaluationInputs& in, long long& scored, std::ostream* log) {
  DetectorEvaluationResult out;
  out.dataset = in.inputs->data().name;
  out.protocol = in.protocol;
  out.evaluation_queries = in.evaluation_frames.size();
  out.tuning_queries = in.threshold_queries > 0 ? std::min<std::size_t>(in.threshold_queries, in.tuning_frames.size())
                                                : in.tuning_frames.size();
  out.fractions = in.fractions;
  out.target_fpr = in.target_fpr;
  for (const auto& d : in.inputs->descriptors) out.descriptors.push_back(d.label);
  for (const auto& method : *in.methods)
    if (!method.detectors.empty()) out.detectors.push_back(method.name);
  for (const auto& a : in.inputs->attacks) {
    out.attacks.push_back(a.label);
    out.threat_models.push_back(a.query_budget ? fmt::format("{}, {} probes", toString(a.threat), a.query_budget)
                                               : toString(a.threat));
  }
  out.unit = in.inputs->data().unit;
  ProgressBar bar(log, "detector evaluation");
  std::size_t done = 0;
  std::size_t total = 0;  // examples, over every descriptor (a detector-aware attack's: one set per detector)
  for (std::size_t d = 0; d < out.descriptors.size(); ++d) total += DescriptorScoring(in, d, out).examples();
  for (std::size_t d = 0; d < out.descriptors.size(); ++d) {
    const auto scores = DescriptorScoring(in, d, out).run(scored, bar, done, total);
    std::size_t k = 0;
    for (const auto& method : *in.methods)
      if (!method.detectors.empty()) {
        addGroups(in, out.descriptors[d], out.detectors[k], scores[k],
                  thresholdScores(in, method, d, scores[k].tune_clean), out.groups);
        ++k;
      }
  }
  sortScores(out.scores);
  return out;
}

}  // namespace advpr
