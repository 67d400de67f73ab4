// Study "detector_evaluation": every method's detector scored offline on the
// evaluation split, clean and attacked (ROC, PR-AUC, rates at target FPRs;
// loop/detector_evaluation.hpp). One unit; its part holds the result, which
// the merge writes (results/detector_evaluation_files.hpp).
#include "run/study.hpp"

#include "loop/detector_evaluation.hpp"
#include "loop/stream_keys.hpp"
#include "results/detector_evaluation_files.hpp"

namespace advpr {

// A part's groups member by member (ROC points and operating points as
// objects: a few thousand per run; the scores, millions, go as bytes).
namespace metrics {
ADVPR_JSON_FIELDS(RocPoint, threshold, fpr, tpr)
}  // namespace metrics
ADVPR_JSON_FIELDS(OperatingPoint, target_fpr, threshold, tpr, tpr_low, tpr_high, fpr, fpr_low, fpr_high)
ADVPR_JSON_FIELDS(DetectionGroup, descriptor, detector, attack, fraction, table_row, share_row, auc, auc_low, auc_high,
                  pr_auc, pr_auc_low, pr_auc_high, clean_examples, attacked_examples, attacked_error, harmful_share, roc,
                  points)
ADVPR_JSON_FIELDS(DetectorEvaluationResult, dataset, protocol, evaluation_queries, tuning_queries, fractions, target_fpr,
                  descriptors, detectors, attacks, threat_models, unit, scores, groups)

namespace {

DetectorEvaluationInputs evaluationInputs(const Manifest& m, const RunInputs& inputs,
                                          const std::vector<MethodFactory>& methods) {
  DetectorEvaluationInputs in;
  in.inputs = &inputs;
  in.methods = &methods;
  const DetectorStageInputs stage = detectorStageInputsOf(m);
  in.examples = stage.examples;
  // Thresholds come from the tuning half of the calibration split, which the
  // learned detectors did not train on (their training scores are overconfident).
  in.tuning_frames = splitFrames(stage, inputs, Split::Tune);
  in.evaluation_frames = splitFrames(stage, inputs, Split::Evaluation);
  in.fractions = m.evaluation.fractions;
  in.target_fpr = m.evaluation.target_fpr;
  in.bootstrap = m.evaluation.bootstrap;
  in.thresholds_from_environments = m.evaluation.thresholds_from_environments;
  in.threshold_queries = m.evaluation.threshold_queries;
  in.seed = m.seed;
  const StreamKeys keys = streamKeys(m.seed, inputs.hashes.query, true);
  in.truth_key = keys.truth;
  in.plugin_key = keys.plugin;
  in.examples.odometer_key = keys.truth;
  in.protocol = protocolDescription(stage);
  if (m.evaluation.thresholds_from_environments)
    in.protocol += "; thresholds from the clean tuning queries of the environments the detectors trained in, "
                   "nothing of this one";
  else if (m.evaluation.threshold_queries > 0)
    in.protocol += fmt::format("; thresholds from the first {} clean tuning queries only", m.evaluation.threshold_queries);
  return in;
}

class DetectorEvaluationMerge final : public StudyMerge {
 public:
  explicit DetectorEvaluationMerge(const RunPlan& run) : run_(run) {}
  void add(const WorkUnit&, const Part& part) override {
    out_.table = writeDetectorEvaluation(run_.output, StudyOf<DetectorEvaluationResult>::payloadOf(part));
    out_.steps = part.steps;
  }
  StudyOutput write() override { return out_; }

 private:
  const RunPlan& run_;
  StudyOutput out_;
};

class DetectorEvaluationStudy final : public StudyOf<DetectorEvaluationResult> {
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

  UnitOutcome execute(const StudyInputs& s, const WorkUnit&, const UnitProgress&) const override {
    long long scored = 0;
    auto result = evaluateDetectors(evaluationInputs(s.manifest, s.inputs, s.methods), scored, s.log);
    return {std::move(result), scored};
  }

  std::unique_ptr<StudyMerge> merger(const RunPlan& run) const override {
    return std::make_unique<DetectorEvaluationMerge>(run);
  }
  std::vector<std::string> resultFiles() const override {  // writeDetectorEvaluation
    return {"detector_scores.csv", "roc.csv", "detector_evaluation.csv", "detector_evaluation.md"};
  }
  db::ResultTables databaseTables() const override {
    using db::Field;
    return {{"detector_evaluation.csv", "evaluation", "evaluation",
             {{"descriptor", Field::Text}, {"detector", Field::Text}, {"attack", Field::Text}, {"fraction", Field::Share},
              {"metric", Field::Key}, {"value", Field::Number}}}};
  }


  Json shape(const Manifest&, std::size_t) const override { return Json::object(); }

  // The writer indexes the names by the scores' fields: a part must hold them.
  std::string problemIn(const RunPlan&, const WorkUnit&, const Part& part) const override {
    const auto& r = StudyOf<DetectorEvaluationResult>::payloadOf(part);
    auto inside = [](std::int32_t i, std::size_t n) { return i >= 0 && static_cast<std::size_t>(i) < n; };
    for (const auto& s : r.scores) {
      const bool clean = s.attack == -1 && s.fraction == -1;
      if (!inside(s.descriptor, r.descriptors.size()) || !inside(s.detector, r.detectors.size()) ||
          !(clean || (inside(s.attack, r.attacks.size()) && inside(s.fraction, r.fractions.size()))))
        return fmt::format("a score of query {} names a descriptor, detector, attack or share it does not list", s.query);
    }
    for (const auto& g : r.groups)
      if (g.points.size() != r.target_fpr.size())
        return fmt::format("group {} has {} operating points for {} target FPRs", g.attack, g.points.size(),
                           r.target_fpr.size());
    return r.groups.empty() ? "it holds no detector groups" : "";
  }
};

}  // namespace

const Study& detectorEvaluationStudy() {
  static const DetectorEvaluationStudy study;
  return study;
}

}  // namespace advpr
