// The detector stage's examples (loop/detector_stage.hpp ExampleBuilder):
// a frame clean or attacked as the loop would see it, for training and for
// the detector evaluation.
//
// A detector-aware attack outside the loop (the detector evaluation): the
// attacker sees what it would see on the robot's bus at the robot's first
// step after a clean fix (that fix and the odometry since), may probe the
// detector under evaluation within its budget, and (white box) knows its
// plugin and parameters. Each probe is a fresh copy of the detector, reset,
// in the example's own state, so the detector that is scored sees only the
// example the attacker sends, in the evaluation's shuffled order.
#include <advpr/error.hpp>

#include "loop/attack_match.hpp"
#include "loop/budgeted_probe.hpp"
#include "loop/detector_stage.hpp"
#include "loop/seen_query.hpp"
#include "loop/world.hpp"

#include <cmath>

namespace advpr {

ExampleBuilder::ExampleBuilder(const ExampleSettings& settings, const RunInputs& in, std::size_t desc, Split split)
    : settings_(settings), data_(onCalibrationTraverse(in, split) ? *in.calibration_dataset : in.data()),
      desc_(onCalibrationTraverse(in, split) ? in.calibration_descriptors.at(desc) : in.descriptors.at(desc)),
      images_(onCalibrationTraverse(in, split) ? (in.calibration_images ? &*in.calibration_images : nullptr)
                                               : in.imageData()),
      odometer_(odometerReadings(data_.query_position, data_.query_odometry, settings.odometry, settings.odometer_key, 0)),
      vector_(desc_.query.cols()), distances_(desc_.reference.rows()) {}

const DetectionInput& ExampleBuilder::build(int i, const AttackEntry* attack, double fraction, Rng& rng,
                                            bool ground_truth, const ProbedDetector* target) {
  const ImageData* images = images_;
  RobotBelief belief;
  if (i > 0) {
    belief.previous_estimate = data_.reference_position[desc_.index->clean(i - 1).index];
    belief.odometry = odometer_[i] - odometer_[i - 1];
  }
  belief.state = settings_.initial_state;
  belief.advance = settings_.initial_advance;
  vector_ = desc_.query.row(i);
  Match match;
  if (!attack) {
    match = desc_.index->clean(i);
    std::copy_n(desc_.index->cleanDistances(i), distances_.size(), distances_.begin());
    if (images) image_ = images->query.at(i);
  } else if (attack->attack->detectorAware()) {
    if (!target) fail("internal: detector-aware attack '{}' built an example without the detector it adapts to", attack->label);
    if (images) image_ = images->query.at(i);  // a feature-space attack leaves the camera's image as it was
    match = attackAdaptively(i, *attack, fraction, rng, belief, *target);
  } else if (images) {
    image_ = attackQueryImage(*images, *attack, i, fraction, rng, &desc_);
    match = matchImage(desc_, image_, vector_, rng, distances_.data());
  } else {
    match = attackAndMatch(desc_, nullptr, *attack, i, fraction, rng, vector_, distances_.data());
  }
  const SeenQuery seen = seenQuery(vector_.data(), static_cast<int>(vector_.size()), distances_.data(),
                                   static_cast<int>(distances_.size()), match, data_.reference_position[match.index],
                                   images ? &image_ : nullptr);
  std::optional<DetectionTruth> truth;
  if (ground_truth)
    truth = DetectionTruth{attack != nullptr,
                           std::abs(seen.matched_position - data_.query_position[i]) <= settings_.tolerance};
  // Step 1 of a traverse whose previous fix is frame i - 1's clean estimate (0 for the first
  // frame, which has none): never the frame itself, which is the truth on a frame-aligned route.
  input_ = detectionInput(i > 0 ? 1 : 0, seen, belief, truth);
  return input_;
}

Match ExampleBuilder::attackAdaptively(int i, const AttackEntry& entry, double fraction, Rng& rng,
                                       const RobotBelief& belief, const ProbedDetector& target) {
  // The probes' own streams, drawn once from the attack's (the example is reproducible whatever the probes draw).
  const std::uint64_t probe_seed = rng();
  std::uint64_t probes = 0;
  FeatureRow candidate;
  std::vector<float> candidate_distances(distances_.size());
  // The match of `candidate` (defended as the robot's front end defends it) and a fresh detector copy's verdict.
  auto judge = [&](std::uint64_t k, const cv::Mat* image) {
    const Match m = desc_.index->match(candidate.data(), candidate_distances.data());
    ProbeOutcome out{m.index, data_.reference_position.at(static_cast<std::size_t>(m.index)), false, 0.0};
    if (target.detector->usesGroundTruth()) return out;  // its verdict would tell whether the match is right
    const auto copy = target.detector->clone();
    copy->reset();
    const SeenQuery seen = seenQuery(candidate.data(), static_cast<int>(candidate.size()), candidate_distances.data(),
                                     static_cast<int>(candidate_distances.size()), m, out.matched_position, image);
    Rng r = Rng::forEvent(probe_seed, 0, kStreamProbe, k);
    const DetectionReport report = copy->detect(detectionInput(i > 0 ? 1 : 0, seen, belief, std::nullopt), r);
    out.flagged = report.attacked;
    out.score = std::isfinite(report.score) ? report.score : 0.0;
    return out;
  };
  const ImageData* images = images_;
  const auto robot = [&] {
    return BudgetedProbe(
        entry, 1, desc_.query.cols(),
        [&](const FeatureRow& q) {
          const std::uint64_t k = probes++;
          candidate = q;
          if (desc_.hasFeatureDefence()) {
            Rng r = Rng::forEvent(probe_seed, 0, kStreamProbeDefence, k);
            desc_.defence->transformFeatures(candidate, r);
          }
          return judge(k, nullptr);
        },
        [&](const cv::Mat& image) {
          const std::uint64_t k = probes++;
          Rng r = Rng::forEvent(probe_seed, 0, kStreamProbeDefence, k);
          candidate = describeImage(desc_, image, true, r);
          return judge(k, &image);
        },
        images ? &images->query.at(static_cast<std::size_t>(i)) : nullptr);
  };
  BudgetedProbe probe = robot(), replica = robot();
  AdaptiveAttackContext a;
  a.threat = entry.threat;
  a.robot = {belief.previous_estimate, belief.odometry};
  a.reference_position = &data_.reference_position;
  if (entry.query_budget > 0) a.probe = &probe;
  if (entry.threat == ThreatModel::WhiteBox) {
    a.detector_plugin = target.plugin;
    a.detector_params = target.params;
    if (target.detector) a.replica = &replica.uncounted();
  }
  if (images) {  // the camera's image attacked, then described through the robot's front end
    image_ = attackQueryImageAdaptively(*images, entry, i, fraction, rng, a, desc_);
    return matchImage(desc_, image_, vector_, rng, distances_.data());
  }
  const auto locations = attackFeatureRow(desc_, entry, i, fraction, rng, vector_, &a);
  return desc_.index->perturbed(i, vector_.data(), locations, distances_.data());
}

}  // namespace advpr
