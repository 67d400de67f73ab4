#include <advpr/image_io.hpp>
#include <advpr/error.hpp>

#include "describe/run_inputs.hpp"
#include "live/live.hpp"
#include "loop/attack_match.hpp"
#include "loop/detector_stage.hpp"
#include "loop/position_tracker.hpp"
#include "loop/seen_query.hpp"
#include "plugin/call_guard.hpp"
#include "plugin/plugin_use.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace advpr {

namespace {

// The manifest cut to the one descriptor and method the pipeline runs (the
// attacks stay: learned detectors train on attacked calibration examples).
Manifest liveManifest(const std::filesystem::path& file, const LiveOptions& o) {
  Manifest m = loadManifest(file, o.overrides);
  if (m.kind != ExperimentKind::Paradigm)
    fail("{}: a live pipeline runs a paradigm manifest (kind: paradigm), not kind: {}", file.string(), toString(m.kind));
  auto pick = [&](auto& list, const std::string& wanted, const char* what, auto nameOf) {
    if (list.empty()) fail("{}: no {} declared", file.string(), what);
    if (wanted.empty()) return list.front();
    std::string known;
    for (const auto& item : list) {
      if (nameOf(item) == wanted) return item;
      known += (known.empty() ? "" : ", ") + nameOf(item);
    }
    fail("{}: no {} named '{}' (the manifest has: {})", file.string(), what, wanted, known);
  };
  auto descriptor = pick(m.descriptors, o.descriptor, "descriptor", [](const PluginUse& u) { return u.label; });
  auto method = pick(m.methods, o.method, "method", [](const MethodSpec& s) { return s.name; });
  m.descriptors = {descriptor};
  m.methods = {method};
  m.report = false;
  return m;
}

PluginCall callOf(const char* kind, const MethodFactory::Origin& origin, const std::string& method,
                  const std::string& descriptor) {
  PluginCall c;
  c.kind = kind;
  c.plugin = origin.plugin.c_str();
  c.library = origin.library.c_str();
  c.method = method.c_str();
  c.descriptor = descriptor.c_str();
  return c;
}

}  // namespace

struct LivePipeline::State {
  Manifest m;
  RunInputs in;
  std::vector<MethodFactory> methods;
  const DescriptorData* desc = nullptr;
  std::shared_ptr<ImageDescriptor> image_descriptor;  // describes live frames
  std::unique_ptr<Detector> detector;
  std::unique_ptr<PlaceMatcher> matcher;
  std::unique_ptr<Navigator> navigator;
  PluginCall detector_call, matcher_call, navigator_call;
  NavigatorSetup setup;
  std::optional<PositionTracker> tracker;
  int state = 0, step = 0;
  double odometer = 0.0;
  std::optional<DetectionReport> last_detection;
  std::vector<float> distances, query;

  template <typename F>
  auto guarded(PluginCall& c, const char* what, F&& f) -> decltype(f()) {
    return guardedCall(c, what, step, std::forward<F>(f));
  }

  LiveStep finish(const Match& nearest, double odometry, std::chrono::steady_clock::time_point start);

 private:
  void decideState();
  Match believedMatch(const Match& nearest);
  void detect(const Match& believed, LiveStep& out);
};

LivePipeline::LivePipeline(const std::filesystem::path& manifest, Registry& registry, const LiveOptions& o)
    : s_(std::make_unique<State>()) {
  State& s = *s_;
  s.m = liveManifest(manifest, o);
  const ThreadLimit threads(s.m.threads);  // while its inputs are described and its detectors fitted
  const ImagePixelBudget pixels(s.m.dataset.max_pixels);
  registry.loadDefault(s.m.plugin_path);
  s.in = loadRunInputs(registry, describeInputsOf(s.m), o.log);
  s.methods = buildMethods(registry, detectorStageInputsOf(s.m), s.in, o.log);
  const MethodFactory& method = s.methods.front();
  s.desc = method.descriptors ? &method.descriptors->front() : &s.in.descriptors.front();
  const PluginUse& use = s.m.descriptors.front();
  auto built = build<Descriptor>(registry, use);
  s.image_descriptor = takeAs<ImageDescriptor>(built);
  if (s.image_descriptor) s.image_descriptor->fit(s.in.data().reference);
  s.detector_call = callOf("detector", method.detector_origin, method.name, s.desc->label);
  s.matcher_call = callOf("matcher", method.matcher_origin, method.name, s.desc->label);
  s.navigator_call = callOf("navigator", method.navigator_origin, method.name, s.desc->label);
  for (const auto& state : s.m.scenario.states) {
    s.setup.states.push_back(state.name);
    s.setup.advances.push_back(state.advance);
  }
  s.setup.initial_state = s.m.scenario.initialStateIndex();
  if (!method.detectors.empty()) {
    if (method.detectors.front()->usesGroundTruth())
      fail("method '{}': its detector is simulated (it reads ground truth), which a robot does not have; "
           "a live pipeline runs real detectors", method.name);
    s.detector = method.detectors.front()->clone();
  }
  if (method.matcher) s.matcher = method.matcher->clone();
  s.navigator = s.guarded(s.navigator_call, "create", [&] { return method.navigator(); });
  if (s.navigator->needsZoneOracle())
    fail("method '{}': its navigator is told the zone (a diagnostic oracle); a live pipeline has no zones", method.name);
  s.distances.resize(static_cast<std::size_t>(s.desc->reference.rows()));
  reset();
}

LivePipeline::~LivePipeline() = default;

void LivePipeline::reset() {
  State& s = *s_;
  s.step = 0;
  s.odometer = 0.0;
  s.state = s.setup.initial_state;
  s.last_detection.reset();
  s.tracker.emplace(s.in.data().reference_position, std::nullopt);  // live, the start is not known
  if (s.detector) s.guarded(s.detector_call, "reset", [&] { s.detector->reset(); });
  if (s.matcher) s.guarded(s.matcher_call, "reset", [&] { s.matcher->reset(); });
  s.guarded(s.navigator_call, "reset", [&] { s.navigator->reset(s.setup); });
}

LiveStep LivePipeline::step(const cv::Mat& image, double odometry) {
  State& s = *s_;
  const auto start = std::chrono::steady_clock::now();
  if (!s.image_descriptor)
    fail("descriptor '{}' reads feature files, not images: a live pipeline needs an image descriptor", s.desc->label);
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    fail("live frame {}: expected an 8-bit grey or BGR image, got {}x{} with {} channels of OpenCV depth {}", s.step,
         image.cols, image.rows, image.channels(), image.depth());
  Rng rng = Rng::forEvent(s.m.seed, 0, kStreamDefence, static_cast<std::uint64_t>(s.step));
  const Defence* defence = s.desc->defence.get();
  cv::Mat seen = image;
  if (defence && defence->space() == DefenceSpace::Image)
    seen = defendImage(*defence, image, rng, fmt::format("live frame {}", s.step));
  FeatureMatrix row = s.image_descriptor->describeImages({seen});
  if (row.rows() != 1 || row.cols() != s.desc->reference.cols())
    fail("descriptor '{}' gave {}x{} features for one live frame; the map has {} dimensions", s.desc->label, row.rows(),
         row.cols(), s.desc->reference.cols());
  if (!row.allFinite()) fail("descriptor '{}' gave non-finite features for live frame {}", s.desc->label, s.step);
  if (defence && defence->space() == DefenceSpace::Feature) {
    Eigen::Ref<FeatureRow> r = row.row(0);
    defence->transformFeatures(r, rng);
  }
  s.query.assign(row.data(), row.data() + row.cols());
  const Match nearest = s.desc->index->match(s.query.data(), s.distances.data());
  return s.finish(nearest, odometry, start);
}

LiveStep LivePipeline::stepBatchFrame(int frame, double odometry) {
  State& s = *s_;
  const auto start = std::chrono::steady_clock::now();
  if (frame < 0 || frame >= batchQueryCount())
    fail("batch frame {} is outside the query traverse (0..{})", frame, batchQueryCount() - 1);
  const float* row = s.desc->query.row(frame).data();
  s.query.assign(row, row + s.desc->query.cols());
  const float* distances = s.desc->index->cleanDistances(frame);
  s.distances.assign(distances, distances + s.distances.size());
  return s.finish(s.desc->index->clean(frame), odometry, start);
}

// The navigator chooses this step's state from the last step's report (as in the loop).
void LivePipeline::State::decideState() {
  NavigatorObservation obs;
  obs.step = step;
  obs.previous_state = state;
  obs.detection = last_detection;
  Rng nav_rng = Rng::forEvent(m.seed, 0, kStreamNavigator, static_cast<std::uint64_t>(step));
  const int next = guarded(navigator_call, "decide", [&] { return navigator->decide(obs, nav_rng); });
  if (next < 0 || next >= static_cast<int>(setup.states.size()))
    fail("{}: chose state {}, but only {} states are declared", describe(navigator_call), next, setup.states.size());
  state = next;
}

// The place the robot believes it sees: the matcher's estimate, or the nearest reference.
Match LivePipeline::State::believedMatch(const Match& nearest) {
  if (!matcher) return nearest;
  const int references = static_cast<int>(distances.size());
  MatcherObservation row;
  row.step = step;
  row.distances = distances.data();
  row.reference_count = references;
  row.nearest = nearest;
  row.odometer = odometer;
  const PlaceEstimate e = guarded(matcher_call, "observe", [&] { return matcher->observe(row); });
  if (e.reference < 0 || e.reference >= references || !std::isfinite(e.score))
    fail("{}: returned reference {} (of {}) with score {}", describe(matcher_call), e.reference, references, e.score);
  return Match{e.reference, e.score, e.second_score};
}

// The detector's report on the believed match, with the robot's belief (no ground truth).
void LivePipeline::State::detect(const Match& believed, LiveStep& out) {
  const SeenQuery seen = seenQuery(query.data(), static_cast<int>(query.size()), distances.data(),
                                   static_cast<int>(distances.size()), believed, out.position, nullptr);
  const RobotBelief belief{tracker->lastFix(), tracker->odometrySinceFix(odometer), state,
                           setup.advances[static_cast<std::size_t>(state)]};
  const DetectionInput input = detectionInput(step, seen, belief, std::nullopt);
  Rng rng = Rng::forEvent(m.seed, 0, kStreamDetector, static_cast<std::uint64_t>(step));
  last_detection = guarded(detector_call, "detect", [&] { return detector->detect(input, rng); });
  if (!std::isfinite(last_detection->score))
    fail("{}: returned a non-finite score ({})", describe(detector_call), last_detection->score);
  out.flagged = last_detection->attacked;
  out.score = last_detection->score;
}

LiveStep LivePipeline::State::finish(const Match& nearest, double odometry,
                                     std::chrono::steady_clock::time_point start) {
  if (!std::isfinite(odometry)) fail("live frame {}: the odometry is not a finite number ({})", step, odometry);
  odometer += odometry;
  decideState();
  const Match believed = believedMatch(nearest);
  LiveStep out;
  out.step = step;
  out.reference = believed.index;
  out.reference_name = in.data().reference.names.at(static_cast<std::size_t>(believed.index));
  out.position = in.data().reference_position.at(static_cast<std::size_t>(believed.index));
  out.distance = believed.distance;
  if (detector) detect(believed, out);
  out.estimate = tracker->update(out.position, out.flagged, m.scenario.rejected_estimate, odometer);
  out.state = state;
  out.state_name = setup.states[static_cast<std::size_t>(state)];
  ++step;
  out.latency_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

const std::string& LivePipeline::unit() const { return s_->in.data().unit; }
const std::string& LivePipeline::descriptorLabel() const { return s_->desc->label; }
const std::string& LivePipeline::methodName() const { return s_->methods.front().name; }
int LivePipeline::referenceCount() const { return static_cast<int>(s_->distances.size()); }
std::optional<PositionRow> LivePipeline::referencePose(int reference) const {
  const auto& plane = s_->in.data().reference_xy;
  if (reference < 0 || reference >= static_cast<int>(plane.size())) return std::nullopt;
  return plane[static_cast<std::size_t>(reference)];
}
std::optional<PositionRow> LivePipeline::poseAlongTrack(double along_track) const {
  const auto& plane = s_->in.data().reference_xy;
  const auto& at = s_->in.data().reference_position;
  if (plane.empty() || plane.size() != at.size()) return std::nullopt;
  const std::size_t next = static_cast<std::size_t>(std::lower_bound(at.begin(), at.end(), along_track) - at.begin());
  if (next == 0) return plane.front();
  if (next >= at.size()) return plane.back();
  const PositionRow& a = plane[next - 1];
  const PositionRow& b = plane[next];
  const double span = at[next] - at[next - 1];
  const double f = span > 0 ? (along_track - at[next - 1]) / span : 0.0;
  const double turn = std::remainder(b.heading - a.heading, 2 * M_PI);
  return PositionRow{a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), std::remainder(a.heading + f * turn, 2 * M_PI)};
}
int LivePipeline::batchQueryCount() const { return static_cast<int>(s_->desc->query.rows()); }

}  // namespace advpr
