// Internal to libadvpr_core: kind detector_evaluation. Every method's
// detector scores the evaluation split's queries, clean and attacked by each
// attack at each share; thresholds for the target FPRs come from the clean
// tuning half of the calibration split. The result is data: the results
// layer writes it (results/detector_evaluation_files.hpp).
#pragma once
#include "loop/detector_stage.hpp"

#include "metrics/roc.hpp"
#include "record/packed_array.hpp"

namespace advpr {

// What detector evaluation reads: its own section of the manifest, the
// described inputs and the methods with their detectors fitted.
struct DetectorEvaluationInputs {
  const RunInputs* inputs = nullptr;
  const std::vector<MethodFactory>* methods = nullptr;
  ExampleSettings examples;
  std::vector<int> tuning_frames, evaluation_frames;  // splitFrames(Tune), splitFrames(Evaluation)
  std::vector<double> fractions, target_fpr;          // evaluation.fractions, evaluation.target_fpr
  bool thresholds_from_environments = false;          // evaluation.thresholds: environments
  int threshold_queries = 0;                          // evaluation.threshold_queries (0: the whole tuning split)
  int bootstrap = 1000;                               // evaluation.bootstrap
  std::uint64_t seed = 1;                             // the bootstrap's
  // Sealed stream keys (loop/stream_keys.hpp): the attacks' content and the
  // scoring order (truth), the detectors' generators (plugin).
  std::uint64_t truth_key = 1, plugin_key = 1;
  std::string protocol;                               // protocolDescription()
};

// One example scored by one detector. Trivially copyable: a part stores
// them as bytes.
struct DetectorScore {
  std::int32_t descriptor, detector;  // indices into the result's names
  std::int32_t attack, fraction;      // -1, -1: the clean query
  std::int32_t query;
  std::int32_t tuning;                // 1: the threshold-tuning split, 0: evaluation
  double score;
};

// The rates at the threshold chosen on the tuning split for one target FPR,
// measured on the evaluation split, with Wilson 95% intervals.
struct OperatingPoint {
  double target_fpr, threshold, tpr, tpr_low, tpr_high, fpr, fpr_low, fpr_high;
};

// One group of attacked examples against the clean ones: an attack at a
// share, an attack over all shares, all attacks at a share, or everything.
struct DetectionGroup {
  std::string descriptor, detector, attack, fraction;  // attack, fraction: "all" when pooled
  bool table_row = false;  // a row of the Markdown table (pooled over shares)
  bool share_row = false;  // a cell of the AUC-by-share table (pooled over attacks)
  double auc = 0, auc_low = 0, auc_high = 0, pr_auc = 0, pr_auc_low = 0, pr_auc_high = 0;
  std::uint64_t clean_examples = 0, attacked_examples = 0;
  // The attacked examples' harm: mean |estimate - true position|, and the
  // share matched outside the tolerance (what "at equal harm" compares).
  double attacked_error = 0, harmful_share = 0;
  std::vector<metrics::RocPoint> roc;
  std::vector<OperatingPoint> points;  // one per target FPR
};

struct DetectorEvaluationResult {
  std::string dataset, protocol;
  std::uint64_t evaluation_queries = 0, tuning_queries = 0;
  std::vector<double> fractions, target_fpr;
  std::vector<std::string> descriptors, detectors, attacks;
  std::vector<std::string> threat_models;  // per attack: "oblivious", or what it knows ("black_box, 16 probes")
  std::string unit = "frames";             // of the localisation errors
  PackedArray<DetectorScore> scores;   // by descriptor, detector, split, attack, share (not scoring order)
  std::vector<DetectionGroup> groups;  // per descriptor, per detector, in the order the files list them
};

// `scored` counts the attacked examples built (each one scored by every detector).
DetectorEvaluationResult evaluateDetectors(const DetectorEvaluationInputs& in, long long& scored, std::ostream* log);

}  // namespace advpr
