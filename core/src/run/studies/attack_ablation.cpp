// Study "attack_ablation": every query attacked (Figs. 3-4), on its own
// (kind attack_ablation) or beside another kind (ablation.with_paradigm).
// Jobs (loop/ablation.hpp) are cut into blocks; the merge concatenates the
// samples in job order.
#include "run/study.hpp"

#include "loop/ablation.hpp"
#include "base/progress.hpp"

#include <advpr/results.hpp>

namespace advpr {

namespace {

// Every ablation sample is an attacked match (an incremental re-score over
// all references); a paradigm step is mostly a cached clean match: measured
// on Nordland's Table II, 106 us per ablation sample vs 5 us per step.
constexpr double kAttackedMatchCost = 20.0;

class AblationMerge final : public StudyMerge {
 public:
  explicit AblationMerge(const RunPlan& run) : run_(run) { result_.descriptors = run.descriptors; }
  void add(const WorkUnit& unit, const Part& part) override {
    const auto& p = std::get<AblationResult>(part.payload);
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

class AttackAblationStudy final : public Study {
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
    const double groups = m.ablation.choose == AblationGroups::Each ? static_cast<double>(m.attacks.list.size()) : 1.0;
    auto addBlocks = [&](int d, int jobs, double job_cost) {
      const int block = (jobs + kUnitBlocks - 1) / kUnitBlocks;
      for (int b = 0; b < jobs; b += block) {
        const int e = std::min(jobs, b + block);
        units.push_back({fmt::format("ablation-{}-j{:04d}-{:04d}", d < 0 ? "all" : "d" + std::to_string(d), b, e),
                         name(), d, b, e, (e - b) * job_cost});
      }
    };
    if (m.attacks.space == AttackSpace::Image)
      addBlocks(-1, ablationJobs(m, nd, static_cast<int>(queries)), groups * fractions * nd * kImageStepCost);
    else
      for (int d = 0; d < nd; ++d)
        addBlocks(d, ablationJobs(m, 1, static_cast<int>(queries)), nq * fractions * kAttackedMatchCost);
  }

  std::vector<UnitOutcome> execute(const StudyInputs& s, const std::vector<const WorkUnit*>& units) const override {
    const int first_job = units.front()->begin;
    ProgressBar bar(s.log, "attack ablation");
    const AblationResult result =
        runAblation(s.manifest, s.inputs.data(), s.inputs.descriptors, s.inputs.attacks, s.inputs.imageData(),
                    [&](int done, int count) { bar(done, count); }, first_job, units.back()->end);
    std::vector<UnitOutcome> out;
    std::size_t offset = 0;
    for (const WorkUnit* block : units) {
      AblationResult part;
      part.descriptors = result.descriptors;
      part.groups = result.groups;
      part.fractions = result.fractions;
      for (int j = block->begin - first_job; j < block->end - first_job; ++j) {
        const std::size_t n = result.job_samples[static_cast<std::size_t>(j)];
        part.samples.insert(part.samples.end(), result.samples.begin() + static_cast<long>(offset),
                            result.samples.begin() + static_cast<long>(offset + n));
        part.job_samples.push_back(n);
        offset += n;
      }
      const auto steps = static_cast<long long>(part.samples.size());
      out.push_back({std::move(part), steps});
    }
    return out;
  }

  std::unique_ptr<StudyMerge> merger(const RunPlan& run) const override { return std::make_unique<AblationMerge>(run); }

  Json payloadJson(const PartPayload& payload) const override {
    const auto& a = std::get<AblationResult>(payload);
    return Json{{"descriptors", a.descriptors}, {"groups", a.groups}, {"fractions", bytesOf(a.fractions)},
                {"samples", bytesOf(a.samples)}};
  }
  PartPayload payloadFrom(const Json& j, const std::filesystem::path& file) const override {
    AblationResult a;
    a.descriptors = j.at("descriptors").get<std::vector<std::string>>();
    a.groups = j.at("groups").get<std::vector<std::string>>();
    a.fractions = valuesOf<double>(j.at("fractions"), file);
    a.samples = valuesOf<AblationSample>(j.at("samples"), file);
    return a;
  }
};

}  // namespace

const Study& attackAblationStudy() {
  static const AttackAblationStudy study;
  return study;
}

}  // namespace advpr
