// Study "detector_evaluation": every method's detector scored offline on the
// evaluation split, clean and attacked (ROC, PR-AUC, rates at target FPRs;
// loop/detector_evaluation.hpp). One unit; its files wait beside its part
// until the merge moves them into the run folder.
#include "run/study.hpp"

#include "loop/detector_evaluation.hpp"

#include <advpr/atomic_file.hpp>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// Copies the files the unit wrote into the run folder.
void moveFilesIntoRun(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  if (!fs::is_directory(from, ec)) return;
  for (const auto& entry : fs::recursive_directory_iterator(from)) {
    if (!entry.is_regular_file()) continue;
    if (entry.path().extension() == ".lock") continue;
    const fs::path target = to / fs::relative(entry.path(), from);
    ensureDirectory(target.parent_path(), "output folder");
    writeFileAtomic(target, readFile(entry.path()));
  }
}

class DetectorEvaluationMerge final : public StudyMerge {
 public:
  explicit DetectorEvaluationMerge(const RunPlan& run) : run_(run) {}
  void add(const WorkUnit& unit, const Part& part) override {
    moveFilesIntoRun(filesDir(partFile(run_, unit)), run_.output);
    out_.table = std::get<DetectorEvaluationPart>(part.payload).table;
    out_.steps = part.steps;
  }
  StudyOutput write() override { return out_; }

 private:
  const RunPlan& run_;
  StudyOutput out_;
};

class DetectorEvaluationStudy final : public Study {
 public:
  const char* name() const override { return "detector_evaluation"; }
  bool runsIn(const Manifest& m) const override { return m.kind == ExperimentKind::DetectorEvaluation; }
  bool needsMethods() const override { return true; }

  void planUnits(const Manifest& m, std::size_t queries, std::vector<WorkUnit>& units) const override {
    const double step_cost = stepCost(m);
    const double scored = static_cast<double>(m.attacks.list.size() * m.evaluation.fractions.size() * m.methods.size());
    units.push_back({"detector_evaluation", name(), -1, 0, 0,
                     static_cast<double>(queries) * scored * static_cast<double>(m.descriptors.size()) * step_cost});
  }

  std::vector<UnitOutcome> execute(const StudyInputs& s, const std::vector<const WorkUnit*>& units) const override {
    std::vector<UnitOutcome> out;
    for (const WorkUnit* unit : units) {
      const fs::path files = filesDir(partFile(s.run, *unit));
      ensureDirectory(files, "parts folder");
      long long scored = 0;
      std::string table = runDetectorEvaluation(s.manifest, s.inputs, s.methods, files, scored, s.log);
      out.push_back({DetectorEvaluationPart{std::move(table)}, scored});
    }
    return out;
  }

  std::unique_ptr<StudyMerge> merger(const RunPlan& run) const override {
    return std::make_unique<DetectorEvaluationMerge>(run);
  }

  Json payloadJson(const PartPayload& payload) const override {
    return Json{{"table", std::get<DetectorEvaluationPart>(payload).table}};
  }
  PartPayload payloadFrom(const Json& j, const fs::path&) const override {
    return DetectorEvaluationPart{j.at("table").get<std::string>()};
  }
};

}  // namespace

const Study& detectorEvaluationStudy() {
  static const DetectorEvaluationStudy study;
  return study;
}

}  // namespace advpr
