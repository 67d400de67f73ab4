// Study "attack_ablation": every query attacked (Figs. 3-4), on its own
// (kind attack_ablation) or beside another kind (ablation.with_paradigm).
// Jobs (loop/ablation.hpp) are cut into blocks; the merge concatenates the
// samples in job order.
#include "run/study.hpp"

#include "loop/ablation.hpp"

#include "results/results.hpp"

namespace advpr {

// A part's result member by member (the samples packed: millions of them).
ADVPR_JSON_FIELDS(AblationResult, descriptors, groups, fractions, samples)

namespace {

// Every ablation sample is an attacked match (an incremental re-score over
// all references); a paradigm step is mostly a cached clean match: measured
// on Nordland's Table II, 106 us per ablation sample vs 5 us per step.
constexpr double kAttackedMatchCost = 20.0;

// Why the samples cannot be jobs [begin, end) of the run's ablation; "" when they can.
// Feature space (one descriptor per unit): job = trial x groups + group, with
// the queries once (clean group) or once per share. Image space: job =
// trial x queries + query, each descriptor under clean and every (group, share).
std::string samplesProblem(const AblationResult& a, const WorkUnit& unit, const Json& shape) {
  const int nq = shape.at("query_frames").get<int>(), nd = shape.at("descriptors").get<int>();
  const int ng = static_cast<int>(a.groups.size()), nf = static_cast<int>(a.fractions.size());
  const int trials = shape.at("trials").get<int>();
  const bool image = shape.at("image_space").get<bool>();
  if (nq < 1 || ng < 1 || nd < 1) return fmt::format("a plan of {} queries, {} groups and {} descriptors", nq, ng, nd);
  std::size_t at = 0;
  for (int job = unit.begin; job < unit.end; ++job) {
    const int trial = image ? job / nq : job / ng;
    const std::size_t count = image ? static_cast<std::size_t>(nd) * (1 + (ng - 1) * nf)
                                    : static_cast<std::size_t>(job % ng == 0 ? nq : nf * nq);
    for (std::size_t k = 0; k < count; ++k, ++at) {
      if (at >= a.samples.size()) return fmt::format("{} samples, fewer than jobs {}..{} have", a.samples.size(), unit.begin, unit.end);
      const AblationSample& x = a.samples[at];
      const bool fits = x.trial == trial && x.trial < trials && x.group >= 0 && x.group < ng && x.fraction_index >= 0 &&
                        x.fraction_index < nf && x.query >= 0 && x.query < nq && x.descriptor >= 0 &&
                        x.descriptor < (image ? nd : 1) && (image ? x.query == job % nq : x.group == job % ng) &&
                        !(x.error < 0);
      if (!fits)
        return fmt::format("sample {} (descriptor {}, group {}, share {}, trial {}, query {}) is not one of job {}'s", at,
                           x.descriptor, x.group, x.fraction_index, x.trial, x.query, job);
    }
  }
  if (at != a.samples.size()) return fmt::format("{} samples, more than jobs {}..{} have ({})", a.samples.size(), unit.begin, unit.end, at);
  return "";
}

class AblationMerge final : public StudyMerge {
 public:
  explicit AblationMerge(const RunPlan& run) : run_(run) { result_.descriptors = run.descriptors; }
  void add(const WorkUnit& unit, const Part& part) override {
    const auto& p = StudyOf<AblationResult>::payloadOf(part);
    if (!started_) {
      started_ = true;
      result_.groups = p.groups;
      result_.fractions = p.fractions;
    }
    for (AblationSample s : p.samples) {
      if (unit.descriptor >= 0) s.descriptor = unit.descriptor;  // the unit's one descriptor is the run's d
      result_.samples.push_back(s);
    }
  }
  StudyOutput write() override {
    const auto& ds = run_.id.dataset;
    return {fmt::format("\n## Attack ablation (every query attacked; errors in {})\n\n", ds.unit_label) +
                writeAblationResults(run_.output, result_, ds.unit, ds.tolerance),
            static_cast<long long>(result_.samples.size())};
  }

 private:
  const RunPlan& run_;
  AblationResult result_;
  bool started_ = false;
};

class AttackAblationStudy final : public StudyOf<AblationResult> {
 public:
  const char* name() const override { return "attack_ablation"; }
  bool runsIn(const Manifest& m) const override {
    return m.kind == ExperimentKind::AttackAblation || m.ablation.with_paradigm;
  }
  bool needsMethods() const override { return false; }

  void planUnits(const Manifest& m, std::size_t queries, std::vector<WorkUnit>& units) const override {
    // Per descriptor in feature space; in image space each attacked image is described by every descriptor at once.
    const double nq = static_cast<double>(queries);
    const int nd = static_cast<int>(m.descriptors.size());
    const double fractions = static_cast<double>(m.ablation.fractions.size());
    const AblationSettings settings = ablationSettingsOf(m);
    const double groups = static_cast<double>(ablationGroups(settings).size() - 1);  // the attacked ones ("clean" aside)
    auto addBlocks = [&](int d, int jobs, double job_cost) {
      const int block = (jobs + kUnitBlocks - 1) / kUnitBlocks;
      for (int b = 0; b < jobs; b += block) {
        const int e = std::min(jobs, b + block);
        units.push_back({fmt::format("ablation-{}-j{:04d}-{:04d}", d < 0 ? "all" : "d" + std::to_string(d), b, e),
                         name(), d, b, e, (e - b) * job_cost});
      }
    };
    if (m.attacks.space == AttackSpace::Image)
      addBlocks(-1, ablationJobs(settings, nd, static_cast<int>(queries)), groups * fractions * nd * kImageStepCost);
    else
      for (int d = 0; d < nd; ++d)
        addBlocks(d, ablationJobs(settings, 1, static_cast<int>(queries)), nq * fractions * kAttackedMatchCost);
  }

  // Every query attacked, whatever the robot does: the data, the
  // descriptors (and their defences), the matching, the attacks, the seed and
  // the ablation's own keys -- not the methods, the scenario, the detectors'
  // calibration and evaluation, the paradigm's trials or the metrics.
  std::optional<Manifest> sharedInputs(const Manifest& m) const override {
    Manifest reads = m;
    const Manifest defaults;
    reads.name.clear();
    reads.trials = defaults.trials;
    reads.scenario = defaults.scenario;
    reads.methods.clear();
    reads.lov_threshold = defaults.lov_threshold;
    reads.calibration = defaults.calibration;
    reads.evaluation = defaults.evaluation;
    return reads;
  }

  Json shape(const Manifest& m, std::size_t queries) const override {
    return Json{{"groups", ablationGroups(ablationSettingsOf(m))},
                {"fractions", m.ablation.fractions},
                {"trials", m.ablation.trials},
                {"descriptors", m.descriptors.size()},
                {"query_frames", queries},
                {"image_space", m.attacks.space == AttackSpace::Image}};
  }

  std::string problemIn(const RunPlan& run, const WorkUnit& unit, const Part& part) const override {
    const Json& shape = run.shapes.at(name());
    const auto& a = StudyOf<AblationResult>::payloadOf(part);
    if (a.groups != shape.at("groups").get<std::vector<std::string>>())
      return fmt::format("its attack groups ({}) are not the run's", fmt::join(a.groups, ", "));
    if (a.fractions != shape.at("fractions").get<std::vector<double>>()) return "its attacked shares are not the run's";
    if (static_cast<long long>(a.samples.size()) != part.steps)
      return fmt::format("it counts {} samples and holds {}", part.steps, a.samples.size());
    return samplesProblem(a, unit, shape);
  }

  UnitOutcome execute(const StudyInputs& s, const WorkUnit& unit, const UnitProgress& progress) const override {
    const AblationInputs in{ablationSettingsOf(s.manifest), &s.inputs.data(), &s.inputs.descriptors, &s.inputs.attacks,
                            s.inputs.imageData()};
    AblationResult part = runAblation(in, progress, unit.begin, unit.end);
    const auto steps = static_cast<long long>(part.samples.size());
    return {std::move(part), steps};
  }

  std::unique_ptr<StudyMerge> merger(const RunPlan& run) const override { return std::make_unique<AblationMerge>(run); }
  std::vector<std::string> resultFiles() const override {  // writeAblationResults
    return {"ablation.csv", "ablation_summary.csv", "ablation.md"};
  }
  db::ResultTables databaseTables() const override {
    using db::Field;
    return {{"ablation_summary.csv", "ablation", "ablation",
             {{"descriptor", Field::Text}, {"attack", Field::Text}, {"fraction", Field::Share}, {"metric", Field::Key},
              {"value", Field::Number}}}};
  }
};

}  // namespace

const Study& attackAblationStudy() {
  static const AttackAblationStudy study;
  return study;
}

}  // namespace advpr
