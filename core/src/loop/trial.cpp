#include "loop/trial.hpp"
#include "loop/attack_match.hpp"
#include "loop/seen_query.hpp"

#include "loop/position_tracker.hpp"
#include "loop/budgeted_probe.hpp"

#include "plugin/call_guard.hpp"

#include <advpr/error.hpp>
#include <advpr/interrupt.hpp>

#include <algorithm>
#include <cmath>

namespace advpr {

TrueMotion::TrueMotion(const MotionSpec& spec, std::uint64_t seed, int trial)
    : spec_(spec), seed_(seed), trial_(trial) {
  if (spec_.speed > 0) speed_error_ = spec_.speed * Rng::forEvent(seed, trial, kStreamMotion, 1ULL << 32).normal();
}

double TrueMotion::next(double at, int advance, int step) const {
  if (spec_.exact()) return at + advance;  // the paper: a commanded frame is a frame driven
  const double segment =
      spec_.segment > 0 ? spec_.segment * Rng::forEvent(seed_, trial_, kStreamMotion, static_cast<std::uint64_t>(step)).normal()
                        : 0.0;
  // At least a tenth of the commanded advance: the robot never stops or reverses, so a traverse ends.
  const double driven = at + advance * std::max(0.1, 1.0 + speed_error_ + segment);
  // And at least onto the next frame (docs/paradigm.md, "True motion"): a frame is the finest position
  // the data has, so a step that stayed on one would show the camera the same image twice -- a
  // bit-identical query a detector could read as "not moved" -- and a trial could outlast its frames.
  return std::max(driven, frameAt(at) + 0.5);
}

int TrueMotion::frameAt(double at) { return static_cast<int>(std::floor(at + 0.5)); }

double atFrame(const std::vector<double>& values, double at) {
  const double last = static_cast<double>(values.size() - 1);
  if (at <= 0) return values.front();
  if (at >= last) return values.back();
  const auto k = static_cast<std::size_t>(at);
  const double frac = at - static_cast<double>(k);
  return frac == 0.0 ? values[k] : values[k] + frac * (values[k + 1] - values[k]);
}

namespace {

// What VPR gave at one step: the single-image match (clean or attacked) and
// what the robot believes from it (its place matcher's estimate, if any).
struct Observation {
  const float* query = nullptr;
  const float* distances = nullptr;
  Match believed;
  double position = 0.0;  // of the believed reference
  const cv::Mat* image = nullptr;
};

class TrialRunner {
 public:
  TrialRunner(const ParadigmInputs& in, const DescriptorData& desc, std::size_t desc_index,
              const MethodFactory& method, const TrialPlan& plan, AttackedMatchCache& cache,
              AttackedImageCache& image_cache, int trial, PluginTrace* trace)
      : in_(in), sc_(in.scenario), desc_(desc), method_(method), plan_(plan), cache_(cache),
        image_cache_(image_cache), trial_(trial), trace_(trace),
        tracker_(in.reference_position, in.scenario.start_known ? std::optional<double>(in.query_position.front()) : std::nullopt) {
    detector_call_ = call("detector", method.detector_origin);
    navigator_call_ = call("navigator", method.navigator_origin);
    matcher_call_ = call("matcher", method.matcher_origin);
    for (std::size_t s = 0; s < sc_.states.size(); ++s) {
      setup_.states.push_back(sc_.states[s].name);
      setup_.advances.push_back(sc_.states[s].advance);
    }
    setup_.initial_state = sc_.initialStateIndex();
    state_ = setup_.initial_state;
    if (!method.detectors.empty()) detector_ = method.detectors.at(desc_index)->clone();
    navigator_ = guarded(navigator_call_, "create", [&] { return method.navigator(); });
    if (method.matcher) place_matcher_ = method.matcher->clone();
    if (detector_) guarded(detector_call_, "reset", [&] { detector_->reset(); });
    if (place_matcher_) guarded(matcher_call_, "reset", [&] { place_matcher_->reset(); });
    guarded(navigator_call_, "reset", [&] { navigator_->reset(setup_); });
    zone_oracle_ = navigator_->needsZoneOracle();
    truth_ = detector_ && detector_->usesGroundTruth();
    wants_distances_ = (detector_ && detector_->needsDistances()) || (place_matcher_ && place_matcher_->needsDistances());
  }

  TrialOutcome run() {
    TrialRecord record(in_, truth_ || zone_oracle_, detector_ != nullptr);
    const int nq = static_cast<int>(desc_.query.rows());
    double at = 0.0;  // the robot's true position along the query traverse, in frames
    for (step_ = 0;; ++step_) {
      const int frame = TrueMotion::frameAt(at);
      if (frame >= nq) break;
      if (decide(frame) && step_ > 0) record.countStateChange();
      StepRecord rec;
      rec.truth = atFrame(in_.query_position, at);
      rec.unsafe = state_ != plan_.zones.safe_state[plan_.zones.zone_of_query[frame]];
      const AttackDraw& draw = plan_.draws[frame];
      rec.attacked = draw.u < (rec.unsafe ? sc_.attack_probability_unsafe : sc_.attack_probability_safe);
      rec.attack = draw.attack;
      const double odometer = atFrame(plan_.odometer, at);
      const Observation seen = observe(frame, draw, rec.attacked, odometer);
      rec.probes = probes_;
      rec.match_error = std::abs(seen.position - rec.truth);
      rec.match_correct = rec.match_error <= in_.tolerance;
      rec.flagged = detector_ && detect(frame, seen, odometer, rec);
      rec.estimate = estimate(seen, rec.flagged, odometer);
      if (in_.scored_frames.empty() || in_.scored_frames[frame]) record.add(rec);
      at = plan_.motion.next(at, sc_.states[state_].advance, step_);
    }
    return record.outcome();
  }

 private:
  PluginCall call(const char* kind, const MethodFactory::Origin& origin) const {
    PluginCall c;
    c.kind = kind;
    c.plugin = origin.plugin.c_str();
    c.library = origin.library.c_str();
    c.method = method_.name.c_str();
    c.descriptor = desc_.label.c_str();
    c.trial = trial_;
    return c;
  }

  // Runs one plugin call with the thread marked as inside it: an exception
  // (or, through the crash handlers, a fatal signal) names the plugin and where.
  template <typename F>
  auto guarded(PluginCall& c, const char* what, F&& f) -> decltype(f()) {
    return guardedCall(c, what, step_, std::forward<F>(f));
  }

  // The navigator chooses this step's state; true if it changed.
  bool decide(int frame) {
    NavigatorObservation obs;  // by field name: a new field cannot shift the others
    obs.step = step_;
    obs.previous_state = state_;
    obs.detection = last_detection_;
    if (zone_oracle_) obs.zone = plan_.zones.zone_of_query[frame];
    Rng rng = Rng::forEvent(in_.plugin_key, trial_, kStreamNavigator, step_);
    const int next = guarded(navigator_call_, "decide", [&] { return navigator_->decide(obs, rng); });
    if (trace_) trace_->push_back({"navigator", step_, static_cast<double>(next), 0.0});
    if (next < 0 || next >= static_cast<int>(sc_.states.size()))
      fail("{}: chose state {}, but only {} states are declared", describe(navigator_call_), next, sc_.states.size());
    const bool changed = next != state_;
    state_ = next;
    return changed;
  }

  // The camera's frame through VPR (attacked or not) and the place matcher.
  Observation observe(int frame, const AttackDraw& draw, bool attacked, double odometer) {
    Observation o;
    const Match* match = &desc_.index->clean(frame);
    o.query = desc_.query.row(frame).data();
    o.distances = wants_distances_ ? desc_.index->cleanDistances(frame) : nullptr;
    probes_ = 0;
    const bool adaptive = attacked && in_.attacks[draw.attack].attack->detectorAware();
    if (adaptive) {
      adaptive_match_ = attackAdaptively(frame, draw, odometer);
      match = &adaptive_match_;
      o.query = adaptive_row_.data();
      if (wants_distances_) o.distances = adaptive_distances_.data();
    } else if (attacked) {
      match = &cache_.match(frame, draw);
      o.query = cache_.vector(frame);
      if (wants_distances_) o.distances = cache_.distances(frame);
    }
    // Plugins get copies in the runner's own buffers: a pointer into the query or distance
    // matrix would tell a plugin which frame the camera delivered (its offset from step 0's).
    if (o.distances) {
      seen_distances_.assign(o.distances, o.distances + desc_.reference.rows());
      o.distances = seen_distances_.data();
    }
    o.believed = *match;
    if (place_matcher_) {
      MatcherObservation row;
      row.step = step_;
      row.distances = o.distances;
      row.reference_count = static_cast<int>(desc_.reference.rows());
      row.nearest = *match;
      row.odometer = odometer;
      const PlaceEstimate e = guarded(matcher_call_, "observe", [&] { return place_matcher_->observe(row); });
      if (trace_) trace_->push_back({"matcher", step_, static_cast<double>(e.reference), e.score});
      if (e.reference < 0 || e.reference >= row.reference_count || !std::isfinite(e.score) ||
          !std::isfinite(e.second_score))
        fail("{}: returned reference {} (of {}) with scores {}, {}; it must name a reference and give finite scores",
             describe(matcher_call_), e.reference, row.reference_count, e.score, e.second_score);
      o.believed = Match{e.reference, e.score, e.second_score};
    }
    if (o.believed.index < 0 || o.believed.index >= static_cast<int>(in_.reference_position.size()))
      fail("internal: step {} of trial {} matched reference {} of {} (method '{}', descriptor '{}')", step_, trial_,
           o.believed.index, in_.reference_position.size(), method_.name, desc_.label);
    o.position = in_.reference_position[o.believed.index];
    if (!detector_) return o;  // only a detector reads the query and its image
    seen_query_.assign(o.query, o.query + desc_.query.cols());
    o.query = seen_query_.data();
    if (in_.images) {  // a copy too: where an image lives is as telling as where a row does
      (adaptive ? adaptive_image_ : attacked ? image_cache_.image(frame, draw, desc_) : in_.images->query[frame])
          .copyTo(seen_image_);
      o.image = &seen_image_;
    }
    return o;
  }

  // A detector-aware attack on this step's clean query, given what its threat
  // model lets it know: the robot's published pose and odometry, probes of
  // the deployed robot within its budget, and (white box) the detector and
  // its parameters -- never the true position. Matched with one full pass;
  // in image space the attacked image is described through the robot's
  // front end first.
  Match attackAdaptively(int frame, const AttackDraw& draw, double odometer) {
    const AttackEntry& entry = in_.attacks[draw.attack];
    adaptive_row_ = desc_.query.row(frame);
    adaptive_distances_.resize(wants_distances_ ? desc_.reference.rows() : 0);
    probes_made_ = 0;
    const auto robot = [&] {
      return BudgetedProbe(
          entry, step_, desc_.query.cols(), [&](const FeatureRow& q) { return probeRobot(q, odometer); },
          [&](const cv::Mat& image) { return probeRobotImage(image, odometer); },
          in_.images ? &in_.images->query.at(static_cast<std::size_t>(frame)) : nullptr);
    };
    BudgetedProbe probe = robot(), replica = robot();
    AdaptiveAttackContext a;
    a.threat = entry.threat;
    a.robot = {tracker_.lastFix(), tracker_.odometrySinceFix(odometer)};
    a.reference_position = &in_.reference_position;
    if (entry.query_budget > 0) a.probe = &probe;
    if (entry.threat == ThreatModel::WhiteBox && detector_) {
      a.detector_plugin = method_.detector_origin.plugin;
      a.detector_params = &method_.detector_params;
      a.replica = &replica.uncounted();
    }
    Rng rng = Rng::forEvent(in_.truth_key, trial_, kStreamAttackContent, frame);
    if (in_.images) {
      adaptive_image_ = attackQueryImageAdaptively(*in_.images, entry, frame, draw.fraction, rng, a, desc_);
      probes_ = probe.used();
      return matchImage(desc_, adaptive_image_, adaptive_row_, rng,
                        wants_distances_ ? adaptive_distances_.data() : nullptr);
    }
    const auto locations = attackFeatureRow(desc_, entry, frame, draw.fraction, rng, adaptive_row_, &a);
    probes_ = probe.used();
    return desc_.index->perturbed(frame, adaptive_row_.data(), locations,
                                  wants_distances_ ? adaptive_distances_.data() : nullptr);
  }

  // What the deployed robot makes of candidate query `q` now: the match, and
  // a copy of its detector in this step's state (a simulated detector, which
  // reads the truth, cannot be probed: its verdict would hand the attacker
  // whether its match is right; the probe reports the match alone).
  ProbeOutcome probeRobot(const FeatureRow& q, double odometer) {
    const std::uint64_t event = nextProbeEvent();
    probe_row_ = q;
    if (desc_.hasFeatureDefence()) {  // the robot's front end defends what the attacker sends
      Rng r = Rng::forEvent(in_.plugin_key, trial_, kStreamProbeDefence, event);
      desc_.defence->transformFeatures(probe_row_, r);
    }
    return judgeProbe(odometer, event, nullptr);
  }
  // An image probe: the robot describes it through its whole front end (image and feature defences).
  ProbeOutcome probeRobotImage(const cv::Mat& image, double odometer) {
    const std::uint64_t event = nextProbeEvent();
    Rng r = Rng::forEvent(in_.plugin_key, trial_, kStreamProbeDefence, event);
    probe_row_ = describeImage(desc_, image, true, r);
    return judgeProbe(odometer, event, &image);
  }
  // This step's probe k: the defence and the detector copy each draw from their own stream at event (step, k).
  std::uint64_t nextProbeEvent() { return (static_cast<std::uint64_t>(step_) << 20) + probes_made_++; }
  // The match of probe_row_ and the verdict of a copy of the detector on it.
  ProbeOutcome judgeProbe(double odometer, std::uint64_t event, const cv::Mat* image) {
    probe_distances_.resize(wants_distances_ ? desc_.reference.rows() : 0);
    const Match m = desc_.index->match(probe_row_.data(), wants_distances_ ? probe_distances_.data() : nullptr);
    ProbeOutcome out{m.index, in_.reference_position.at(static_cast<std::size_t>(m.index)), false, 0.0};
    if (!detector_ || truth_) return out;
    const auto copy = detector_->clone();
    const SeenQuery seen = seenQuery(probe_row_.data(), static_cast<int>(probe_row_.size()),
                                     wants_distances_ ? probe_distances_.data() : nullptr,
                                     static_cast<int>(desc_.reference.rows()), m, out.matched_position, image);
    const RobotBelief belief = beliefAt(odometer);
    Rng rng = Rng::forEvent(in_.plugin_key, trial_, kStreamProbe, event);
    const DetectionReport report = guarded(detector_call_, "detect (probed by an attack)",
                                           [&] { return copy->detect(detectionInput(step_, seen, belief, std::nullopt), rng); });
    out.flagged = report.attacked;
    out.score = std::isfinite(report.score) ? report.score : 0.0;
    return out;
  }

  // What the robot believes at this step, as a detector reads it.
  RobotBelief beliefAt(double odometer) const {
    return {tracker_.lastFix(), tracker_.odometrySinceFix(odometer), state_, sc_.states[state_].advance};
  }

  // The detector's verdict on this step's estimate (true: rejected).
  bool detect(int frame, const Observation& o, double odometer, const StepRecord& rec) {
    const SeenQuery seen = seenQuery(o.query, static_cast<int>(desc_.query.cols()), o.distances,
                                     static_cast<int>(desc_.reference.rows()), o.believed, o.position, o.image);
    const RobotBelief belief = beliefAt(odometer);
    std::optional<DetectionTruth> truth;
    if (truth_) truth = DetectionTruth{rec.attacked, rec.match_correct};
    const DetectionInput input = detectionInput(step_, seen, belief, truth);
    // A simulated detector draws by place: every method sees the same draw at a place (the paper's
    // CRN; it reads the truth anyway). A real one by step, under the plugin key: a generator keyed
    // by the frame hands over the frame to whoever copies it and tries the frames.
    Rng rng = truth_ ? Rng::forEvent(in_.truth_key, trial_, kStreamDetector, static_cast<std::uint64_t>(frame))
                     : Rng::forEvent(in_.plugin_key, trial_, kStreamDetector, static_cast<std::uint64_t>(step_));
    last_detection_ = guarded(detector_call_, "detect", [&] { return detector_->detect(input, rng); });
    if (!std::isfinite(last_detection_->score))
      fail("{}: returned a non-finite score ({})", describe(detector_call_), last_detection_->score);
    if (trace_) trace_->push_back({"detector", step_, last_detection_->attacked ? 1.0 : 0.0, last_detection_->score});
    return last_detection_->attacked;
  }

  // The robot's position after this step; empty: excluded from the errors.
  std::optional<double> estimate(const Observation& o, bool rejected, double odometer) {
    return tracker_.update(o.position, rejected, sc_.rejected_estimate, odometer);
  }

  const ParadigmInputs& in_;
  const ScenarioSpec& sc_;
  const DescriptorData& desc_;
  const MethodFactory& method_;
  const TrialPlan& plan_;
  AttackedMatchCache& cache_;
  AttackedImageCache& image_cache_;
  int trial_;
  PluginTrace* trace_;
  PluginCall detector_call_, navigator_call_, matcher_call_;
  NavigatorSetup setup_;
  std::unique_ptr<Detector> detector_;
  std::unique_ptr<Navigator> navigator_;
  std::unique_ptr<PlaceMatcher> place_matcher_;
  bool zone_oracle_ = false, truth_ = false, wants_distances_ = false;
  PositionTracker tracker_;
  int state_ = 0;
  int step_ = -1;
  std::optional<DetectionReport> last_detection_;
  std::vector<float> seen_query_, seen_distances_;  // what plugins read this step (copies: see observe)
  // A detector-aware attack's step: its vector, match and distances, and its probes' buffers.
  FeatureRow adaptive_row_, probe_row_;
  std::vector<float> adaptive_distances_, probe_distances_;
  Match adaptive_match_;
  int probes_ = 0;
  std::uint64_t probes_made_ = 0;  // this step's probes so far (under query_budget <= 10^6 < 2^20)
  cv::Mat seen_image_, adaptive_image_;
};

}  // namespace

TrialOutcome runTrial(const ParadigmInputs& in, const DescriptorData& desc, std::size_t desc_index,
                      const MethodFactory& method, const TrialPlan& plan, AttackedMatchCache& cache,
                      AttackedImageCache& image_cache, int trial, PluginTrace* trace) {
  return TrialRunner(in, desc, desc_index, method, plan, cache, image_cache, trial, trace).run();
}

}  // namespace advpr
