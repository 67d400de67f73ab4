#include <advpr/error.hpp>
#include <advpr/interrupt.hpp>
#include <advpr/metrics.hpp>
#include <advpr/paradigm.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <thread>

namespace advpr {

ZonePlan planZones(const std::vector<double>& query_position, int zones, int states, ZoneAllocation allocation,
                   std::uint64_t seed, int trial) {
  if (query_position.empty()) fail("the query traverse is empty");
  ZonePlan plan;
  const double start = query_position.front(), length = query_position.back() - start;
  for (double p : query_position) {
    int z = length > 0 ? static_cast<int>(std::floor((p - start) / length * zones)) : 0;
    plan.zone_of_query.push_back(std::clamp(z, 0, zones - 1));
  }
  Rng rng = Rng::forEvent(seed, trial, kStreamZones, 0);
  if (allocation == ZoneAllocation::Independent) {
    // The paper: each zone's safe state drawn at random, counts only roughly equal.
    for (int z = 0; z < zones; ++z) plan.safe_state.push_back(static_cast<int>(rng.below(states)));
    return plan;
  }
  // Balanced allocation (counts differ by at most one), shuffled per trial.
  // A random offset decides which states get the extra zone when zones % states != 0.
  const int offset = static_cast<int>(rng.below(states));
  for (int z = 0; z < zones; ++z) plan.safe_state.push_back((z + offset) % states);
  for (int z = zones - 1; z > 0; --z) std::swap(plan.safe_state[z], plan.safe_state[rng.below(z + 1)]);
  return plan;
}

std::vector<double> odometerReadings(const std::vector<double>& query_position, const OdometrySpec& odometry,
                                     std::uint64_t seed, int trial) {
  const std::size_t n = query_position.size();
  std::vector<double> reading(n, 0.0);
  // The scale error is drawn once per trial (index n: no frame uses it), the
  // jitter once per frame-to-frame segment, so every method sees the same odometer.
  Rng scale_rng = Rng::forEvent(seed, trial, kStreamOdometry, n);
  const double scale = odometry.drift * scale_rng.normal();
  for (std::size_t f = 1; f < n; ++f) {
    Rng rng = Rng::forEvent(seed, trial, kStreamOdometry, f - 1);
    const double jitter = odometry.jitter * rng.normal();
    const double driven = query_position[f] - query_position[f - 1];
    reading[f] = reading[f - 1] + driven * (1.0 + scale + jitter);
  }
  return reading;
}

DetectorSetup detectorSetup(const DescriptorData& desc, const ImageData* images,
                            const std::vector<double>& reference_position, const std::string& unit) {
  DetectorSetup setup;
  setup.reference = &desc.reference;
  setup.reference_position = &reference_position;
  setup.reference_images = images ? &images->reference : nullptr;
  setup.unit = unit;
  setup.descriptor = desc.label;
  return setup;
}

cv::Mat attackQueryImage(const ImageData& images, const Attack& attack, int i, double fraction, Rng& rng,
                         const DescriptorData* target) {
  cv::Mat image = images.query.at(i).clone();
  ImageAttackContext ctx{images.reference, images.query, i, fraction};
  if (attack.usesGroundTruth()) ctx.true_reference = images.true_match.at(i);
  if (attack.queriesDescriptor()) {
    if (!target) fail("internal: an attack that queries the descriptor was run without one");
    ctx.describe = [target](const cv::Mat& im, bool through_defence, Rng& r) {
      return describeImage(*target, im, through_defence, r);
    };
  }
  attack.attackImage(image, ctx, rng);
  return image;
}

FeatureMatrix describeImages(const DescriptorData& desc, const std::vector<cv::Mat>& images, bool through_defence,
                             std::vector<Rng>& rngs) {
  if (!desc.image_descriptor)
    fail("descriptor '{}' does not work on images, so it cannot be used with attacks.space: image", desc.label);
  if (rngs.size() != images.size()) fail("internal: {} random streams for {} images", rngs.size(), images.size());
  const bool defended = through_defence && desc.defence;
  const Eigen::Index dim = desc.attackableQuery().cols();
  const std::size_t batch = std::max(1, desc.image_descriptor->batchSize());
  FeatureMatrix described(static_cast<Eigen::Index>(images.size()), dim);
  for (std::size_t begin = 0; begin < images.size(); begin += batch) {
    const std::size_t end = std::min(images.size(), begin + batch);
    std::vector<cv::Mat> seen(images.begin() + begin, images.begin() + end);
    if (defended && desc.defence->space() == DefenceSpace::Image)
      for (std::size_t j = begin; j < end; ++j)
        seen[j - begin] = defendImage(*desc.defence, images[j], rngs[j], desc.label);
    const FeatureMatrix part = desc.image_descriptor->describeImages(seen);
    if (part.rows() != static_cast<Eigen::Index>(seen.size()) || part.cols() != dim)
      fail("descriptor '{}' gave {} x {} features for {} attacked images, {} dimensions for the traverse", desc.label,
           part.rows(), part.cols(), seen.size(), dim);
    described.middleRows(static_cast<Eigen::Index>(begin), part.rows()) = part;
  }
  if (defended && desc.hasFeatureDefence())
    for (Eigen::Index j = 0; j < described.rows(); ++j) {
      FeatureRow vector = described.row(j);
      desc.defence->transformFeatures(vector, rngs[j]);
      described.row(j) = vector;
    }
  return described;
}

FeatureRow describeImage(const DescriptorData& desc, const cv::Mat& image, bool through_defence, Rng& rng) {
  std::vector<Rng> streams{rng};
  FeatureRow vector = describeImages(desc, {image}, through_defence, streams).row(0);
  rng = streams[0];  // the caller's stream goes on after the defence's draws
  return vector;
}

Match matchImage(const DescriptorData& desc, const cv::Mat& image, Eigen::Ref<FeatureRow> vector, Rng& rng,
                 float* distances) {
  vector = describeImage(desc, image, true, rng);
  return desc.matcher->match(vector.data(), distances);
}

// Attacks the feature vector of query i in place; returns the locations
// where it now differs from the clean query the matcher holds. With a
// feature defence the attack writes the undefended descriptor and the
// defence (drawing from `rng` after the attack) then acts on all of it.
static std::vector<int> attackFeatureRow(const DescriptorData& desc, const Attack& attack, int i, double fraction,
                                         Rng& rng, Eigen::Ref<FeatureRow> vector) {
  FeatureAttackContext ctx{desc.attackableReference(), desc.attackableQuery(), i, fraction, desc.value_min,
                           desc.value_max};
  if (!desc.hasFeatureDefence()) return attack.attackFeatures(vector, ctx, rng);
  vector = desc.undefended_query.row(i);
  attack.attackFeatures(vector, ctx, rng);
  desc.defence->transformFeatures(vector, rng);
  std::vector<int> changed;
  for (int k = 0; k < vector.size(); ++k)
    if (vector[k] != desc.query(i, k)) changed.push_back(k);
  return changed;
}

Match attackAndMatch(const DescriptorData& desc, const ImageData* images, const Attack& attack, int i,
                     double fraction, Rng& rng, Eigen::Ref<FeatureRow> vector, float* distances) {
  if (!images) {
    const auto locations = attackFeatureRow(desc, attack, i, fraction, rng, vector);
    return desc.matcher->perturbed(i, vector.data(), locations, distances);
  }
  const cv::Mat attacked = attackQueryImage(*images, attack, i, fraction, rng, &desc);
  return matchImage(desc, attacked, vector, rng, distances);
}

namespace {

// Everything one trial needs about the attack at query i, drawn once and
// shared by all methods (common random numbers).
struct AttackDraw {
  double u;       // attacked if u < probability of the current state
  int attack;     // index into the attack list
  double fraction;
};

AttackDraw drawAttack(const ParadigmInputs& in, int trial, int query) {
  Rng rng = Rng::forEvent(in.seed, trial, kStreamAttackDraw, query);
  AttackDraw d;
  d.u = rng.uniform();
  d.attack = static_cast<int>(rng.below(in.attacks.size()));
  d.fraction = rng.uniform(in.fraction_min, in.fraction_max);
  return d;
}

// Image space: the attacked image of query i in a trial, computed on first
// use and shared by every descriptor (the draw does not depend on it) --
// except for attacks that query the descriptor, which make one per descriptor.
class AttackedImageCache {
 public:
  AttackedImageCache(const ParadigmInputs& in, int trial) : in_(in), trial_(trial) {}
  // The attacked image of query i against `target` (only attacks that query
  // the descriptor depend on it).
  const cv::Mat& image(int i, const AttackDraw& draw, const DescriptorData& target) {
    const Attack& attack = *in_.attacks[draw.attack].attack;
    auto& images = images_[attack.queriesDescriptor() ? &target : nullptr];
    if (images.empty()) images.resize(in_.query_position.size());  // nothing is allocated in feature space
    cv::Mat& image = images[i];
    if (image.empty()) {
      Rng rng = Rng::forEvent(in_.seed, trial_, kStreamAttackContent, i);
      image = attackQueryImage(*in_.images, attack, i, draw.fraction, rng, &target);
    }
    return image;
  }

 private:
  const ParadigmInputs& in_;
  int trial_;
  std::map<const DescriptorData*, std::vector<cv::Mat>> images_;  // [null]: shared by every descriptor
};

// Attacked vectors, matches and (when a detector reads them) distance rows,
// shared by every method of a trial (common random numbers make them
// identical). Every query a method could see attacked (its draw below the
// larger attack probability) is attacked and matched up front: in feature
// space in one batch (Matcher::perturbedBatch: the trial's queries per block
// of references), in image space described in batches of the descriptor's
// `batch` when it is above 1 (one network call each). Otherwise, and with
// ADVPR_PER_QUERY_MATCHING=1 (the reference path the tests and benchmark
// compare against), each on first use.
class AttackedMatchCache {
 public:
  AttackedMatchCache(const ParadigmInputs& in, const DescriptorData& desc, int trial, AttackedImageCache* images,
                     bool keep_distances, const std::vector<AttackDraw>& draws, bool batched)
      : in_(in), desc_(desc), trial_(trial), images_(images), keep_distances_(keep_distances),
        slot_(desc_.query.rows(), -1) {
    // Image space with a descriptor that describes one image per call: on
    // first use, so only the images some method sees attacked are made and
    // the network runs while the other trial thread attacks (up front, 18%
    // more images and 28% fewer per second: docs/performance.md).
    if (!batched || (images_ && imagesPerCall() <= 1)) return;
    const double p = std::max(in.scenario.attack_probability_safe, in.scenario.attack_probability_unsafe);
    std::vector<int> queries;
    for (int i = 0; i < static_cast<int>(draws.size()); ++i)
      if (draws[i].u < p) queries.push_back(i);
    reserve(static_cast<int>(queries.size()));
    if (images_) {
      matchImagesInBatches(queries, draws);
      return;
    }
    std::vector<std::vector<int>> locations(queries.size());
    std::vector<Matcher::PerturbedQuery> batch(queries.size());
    for (std::size_t j = 0; j < queries.size(); ++j) {
      const int i = queries[j];
      const int s = take(i);
      auto row = vectors_.row(s);
      Rng rng = Rng::forEvent(in.seed, trial, kStreamAttackContent, i);
      locations[j] = attackFeatureRow(desc_, *in.attacks[draws[i].attack].attack, i, draws[i].fraction, rng, row);
      batch[j] = {i, row.data(), &locations[j], distanceRow(s)};
    }
    const auto matches = desc_.matcher->perturbedBatch(batch);
    for (std::size_t j = 0; j < queries.size(); ++j) matches_[slot_[queries[j]]] = matches[j];
  }

  const Match& match(int i, const AttackDraw& draw) {
    if (slot_[i] < 0) {
      if (vectors_.rows() == 0) reserve(static_cast<int>(desc_.query.rows()));
      const int s = take(i);
      auto row = vectors_.row(s);
      float* distances = distanceRow(s);
      if (images_) {
        Rng rng = Rng::forEvent(in_.seed, trial_, kStreamDefence, i);
        matches_[s] = matchImage(desc_, images_->image(i, draw, desc_), row, rng, distances);
        ++described_;
      } else {
        Rng rng = Rng::forEvent(in_.seed, trial_, kStreamAttackContent, i);
        matches_[s] = attackAndMatch(desc_, nullptr, *in_.attacks[draw.attack].attack, i, draw.fraction, rng, row,
                                     distances);
      }
    }
    return matches_[slot_[i]];
  }
  // Image space: how many attacked images this cache described.
  long long describedImages() const { return described_; }
  // The attacked vector and distance row of query i (valid after match(i, ...)).
  const float* vector(int i) const { return vectors_.row(slot_[i]).data(); }
  const float* distances(int i) { return distanceRow(slot_[i]); }

 private:
  int imagesPerCall() const { return desc_.image_descriptor ? desc_.image_descriptor->batchSize() : 1; }

  void matchImagesInBatches(const std::vector<int>& queries, const std::vector<AttackDraw>& draws) {
    std::vector<cv::Mat> attacked;
    std::vector<Rng> rngs;
    rngs.reserve(queries.size());
    for (const int i : queries) {
      attacked.push_back(images_->image(i, draws[i], desc_));
      rngs.push_back(Rng::forEvent(in_.seed, trial_, kStreamDefence, i));
    }
    const FeatureMatrix described = describeImages(desc_, attacked, true, rngs);
    described_ += static_cast<long long>(queries.size());
    for (std::size_t j = 0; j < queries.size(); ++j) {
      const int s = take(queries[j]);
      vectors_.row(s) = described.row(static_cast<Eigen::Index>(j));
      matches_[s] = desc_.matcher->match(vectors_.row(s).data(), distanceRow(s));
    }
  }

  // Room for `count` attacked queries (the batch; or every query, on first use).
  void reserve(int count) {
    vectors_.resize(count, desc_.query.cols());
    matches_.resize(count);
    if (keep_distances_) distances_.resize(count, desc_.reference.rows());
  }
  // The next free slot for query i, its vector set to the clean one (the attack changes it in place).
  int take(int i) {
    if (used_ >= vectors_.rows()) fail("internal: attacked query {} outside the {} planned", i, vectors_.rows());
    vectors_.row(used_) = desc_.query.row(i);
    return slot_[i] = used_++;
  }
  float* distanceRow(int s) { return distances_.size() ? distances_.row(s).data() : nullptr; }

  const ParadigmInputs& in_;
  const DescriptorData& desc_;
  int trial_;
  AttackedImageCache* images_;  // null in feature space
  bool keep_distances_;
  std::vector<int> slot_;       // query -> row of vectors_/matches_/distances_, -1 before
  int used_ = 0;
  std::vector<Match> matches_;
  FeatureMatrix vectors_;
  FeatureMatrix distances_;  // empty unless a detector reads distance rows
  long long described_ = 0;
};

// What is shared by every descriptor and method of one trial.
struct TrialPlan {
  ZonePlan zones;
  std::vector<AttackDraw> draws;
  std::vector<double> odometer;
};

struct TrialOutcome {
  Properties metrics;
  std::vector<float> errors;
};

// The robot's position estimate: the last accepted fix moved on by the
// (drifting) odometer, or -- before any fix, when the start is unknown -- the
// median of a uniform prior over the part of the route it can still be on.
class PositionTracker {
 public:
  PositionTracker(const ParadigmInputs& in, const std::vector<double>& odometer)
      : odometer_(odometer), route_start_(*std::min_element(in.reference_position.begin(), in.reference_position.end())),
        route_end_(*std::max_element(in.reference_position.begin(), in.reference_position.end())) {
    if (in.scenario.start_known) fix_ = in.query_position.front();
  }
  const std::optional<double>& lastFix() const { return fix_; }
  double odometrySinceFix(int frame) const { return odometer_[frame] - odometer_[fix_frame_]; }
  void accept(double position, int frame) {
    fix_ = position;
    fix_frame_ = frame;
  }
  double deadReckoning(int frame) const {
    const double driven = odometrySinceFix(frame);
    if (fix_) return *fix_ + driven;
    return std::min(route_end_, 0.5 * (route_start_ + std::max(0.0, driven) + route_end_));
  }
  double hold() const { return fix_ ? *fix_ : 0.5 * (route_start_ + route_end_); }

 private:
  const std::vector<double>& odometer_;
  double route_start_, route_end_;
  std::optional<double> fix_;
  int fix_frame_ = 0;
};

// Detections against ground truth, for the measured TP/FP rates (metrics only:
// nothing here reaches the robot).
struct DetectionCounts {
  std::vector<double> attacked_steps, attacked_flags;  // per attack
  double clean_steps = 0, clean_flags = 0;
  void add(bool attacked, int attack, bool flagged) {
    if (!attacked) {
      clean_steps += 1;
      clean_flags += flagged;
      return;
    }
    attacked_steps[attack] += 1;
    attacked_flags[attack] += flagged;
  }
  void appendTo(Properties& out, const std::vector<AttackEntry>& attacks) const {
    double steps = 0, flags = 0;
    for (std::size_t a = 0; a < attacks.size(); ++a) {
      steps += attacked_steps[a];
      flags += attacked_flags[a];
    }
    out.emplace_back("attacked_steps", steps);
    out.emplace_back("flags_on_attacked", flags);
    out.emplace_back("clean_steps", clean_steps);
    out.emplace_back("flags_on_clean", clean_flags);
    for (std::size_t a = 0; a < attacks.size(); ++a) {
      out.emplace_back("attacked_steps:" + attacks[a].label, attacked_steps[a]);
      out.emplace_back("flags_on_attacked:" + attacks[a].label, attacked_flags[a]);
    }
  }
};

TrialOutcome simulate(const ParadigmInputs& in, const DescriptorData& desc, std::size_t desc_index,
                      const MethodFactory& method, const TrialPlan& plan, AttackedMatchCache& cache,
                      AttackedImageCache& image_cache, int trial) {
  const ScenarioSpec& sc = in.scenario;
  NavigatorSetup setup;
  for (std::size_t s = 0; s < sc.states.size(); ++s) {
    setup.states.push_back(sc.states[s].name);
    setup.advances.push_back(sc.states[s].advance);
  }
  setup.initial_state = sc.initialStateIndex();
  auto detector = method.detectors.empty() ? nullptr : method.detectors.at(desc_index)->clone();
  auto navigator = method.navigator();
  auto place_matcher = method.matcher ? method.matcher->clone() : nullptr;
  if (detector) detector->reset();
  if (place_matcher) place_matcher->reset();
  navigator->reset(setup);
  const bool oracle = navigator->needsZoneOracle();
  const bool truth = detector && detector->usesGroundTruth();
  const bool wants_distances =
      (detector && detector->needsDistances()) || (place_matcher && place_matcher->needsDistances());
  const int reference_count = static_cast<int>(desc.reference.rows());
  const ZonePlan& zones = plan.zones;

  const int nq = static_cast<int>(desc.query.rows());
  std::vector<bool> attacked, unsafe, rejected;
  std::vector<double> estimate, truth_pos;
  int state = setup.initial_state;
  std::optional<DetectionReport> last_detection;
  PositionTracker tracker(in, plan.odometer);
  int detections = 0, state_changes = 0, steps = 0, excluded = 0;
  DetectionCounts counts{std::vector<double>(in.attacks.size()), std::vector<double>(in.attacks.size())};

  for (int i = 0, step = 0; i < nq; ++step) {
    NavigatorObservation obs;  // by field name: a new field cannot shift the others
    obs.step = step;
    obs.previous_state = state;
    obs.detection = last_detection;
    if (oracle) obs.zone = zones.zone_of_query[i];
    Rng nav_rng = Rng::forEvent(in.seed, trial, kStreamNavigator, step);
    const int next_state = navigator->decide(obs, nav_rng);
    if (next_state < 0 || next_state >= static_cast<int>(sc.states.size()))
      fail("navigator of method '{}' chose state {}, but only {} states are declared", method.name,
           next_state, sc.states.size());
    if (step > 0 && next_state != state) ++state_changes;
    state = next_state;

    const bool is_unsafe = state != zones.safe_state[zones.zone_of_query[i]];
    const double p = is_unsafe ? sc.attack_probability_unsafe : sc.attack_probability_safe;
    const AttackDraw& draw = plan.draws[i];
    const bool is_attacked = draw.u < p;
    const Match* match = &desc.matcher->clean(i);
    const float* seen = desc.query.row(i).data();
    const float* distances = wants_distances ? desc.matcher->cleanDistances(i) : nullptr;
    if (is_attacked) {
      match = &cache.match(i, draw);
      seen = cache.vector(i);
      if (wants_distances) distances = cache.distances(i);
    }
    // What the robot believes: the single-image match, or its matcher's estimate from the rows seen so far.
    Match believed = *match;
    if (place_matcher) {
      MatcherObservation seen_row;
      seen_row.step = step;
      seen_row.distances = distances;
      seen_row.reference_count = reference_count;
      seen_row.nearest = *match;
      seen_row.odometer = plan.odometer[i];
      const PlaceEstimate e = place_matcher->observe(seen_row);
      if (e.reference < 0 || e.reference >= reference_count || !std::isfinite(e.score) || !std::isfinite(e.second_score))
        fail("matcher of method '{}' returned reference {} (of {}) with scores {}, {}; it must name a reference "
             "and give finite scores", method.name, e.reference, reference_count, e.score, e.second_score);
      believed = Match{e.reference, e.score, e.second_score};
    }
    match = &believed;
    const double vpr_position = in.reference_position[match->index];
    bool is_rejected = false;
    if (detector) {
      DetectionInput input;
      input.step = step;
      input.query_index = i;
      input.query = seen;
      input.dim = static_cast<int>(desc.query.cols());
      input.distances = distances;
      input.reference_count = static_cast<int>(desc.reference.rows());
      input.matched_reference = match->index;
      input.matched_position = vpr_position;
      input.best_distance = match->distance;
      input.second_distance = match->second_distance;
      input.previous_estimate = tracker.lastFix();
      input.odometry = tracker.odometrySinceFix(i);
      input.state = state;
      input.advance = sc.states[state].advance;
      if (in.images) input.image = is_attacked ? &image_cache.image(i, draw, desc) : &in.images->query[i];
      if (truth) input.attacked = is_attacked;
      Rng det_rng = Rng::forEvent(in.seed, trial, kStreamDetector, i);
      last_detection = detector->detect(input, det_rng);
      if (!std::isfinite(last_detection->score))
        fail("detector of method '{}' returned a non-finite score", method.name);
      is_rejected = last_detection->attacked;
      detections += is_rejected;
      counts.add(is_attacked, draw.attack, is_rejected);
    }
    std::optional<double> position;
    if (!is_rejected || sc.rejected_estimate == RejectedEstimate::Accept) {
      position = vpr_position;
      tracker.accept(vpr_position, i);
    } else if (sc.rejected_estimate == RejectedEstimate::DeadReckoning) {
      position = tracker.deadReckoning(i);
    } else if (sc.rejected_estimate == RejectedEstimate::HoldLast) {
      position = tracker.hold();
    }
    attacked.push_back(is_attacked);
    unsafe.push_back(is_unsafe);
    rejected.push_back(is_rejected);
    if (position) {
      estimate.push_back(*position);
      truth_pos.push_back(in.query_position[i]);
    } else {
      ++excluded;
    }
    ++steps;
    i += sc.states[state].advance;
  }

  TrialOutcome out;
  const auto errors = metrics::alongTrackErrors(estimate, truth_pos);
  out.errors.assign(errors.begin(), errors.end());
  const double attacked_share = metrics::share(attacked);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const bool none = errors.empty();  // every step excluded
  out.metrics = {
      {"steps", static_cast<double>(steps)},
      {"mean_error", none ? nan : metrics::mean(errors)},
      {"median_error", none ? nan : metrics::median(errors)},
      {"max_error", none ? nan : metrics::max(errors)},
      {"recall_at_1", none ? nan : metrics::recallAt(errors, in.tolerance)},
      {"attacked_share", attacked_share},
      {"unsafe_share", metrics::share(unsafe)},
      {"longest_attack", static_cast<double>(metrics::longestRun(attacked))},
      {"rejected_share", metrics::share(rejected)},
      {"excluded_share", static_cast<double>(excluded) / steps},
      {"detections", static_cast<double>(detections)},
      {"state_changes", static_cast<double>(state_changes)},
      {"loss_of_vehicle", metrics::lossOfVehicle(attacked_share, in.lov_threshold) ? 1.0 : 0.0},
  };
  if (detector) counts.appendTo(out.metrics, in.attacks);
  return out;
}

}  // namespace

ParadigmResult runParadigm(const ParadigmInputs& in, const std::function<void(int, int)>& progress) {
  if (!in.descriptors || in.descriptors->empty()) fail("the paradigm needs at least one descriptor");
  if (in.attacks.empty()) fail("the paradigm needs at least one attack");
  if (in.methods.empty()) fail("the paradigm needs at least one method");
  const auto& descs = *in.descriptors;
  const int nq = static_cast<int>(in.query_position.size());
  for (const auto& d : descs)
    if (d.query.rows() != nq || d.reference.rows() != static_cast<Eigen::Index>(in.reference_position.size()))
      fail("descriptor '{}' has {}/{} rows for {}/{} reference/query frames", d.label, d.reference.rows(),
           d.query.rows(), in.reference_position.size(), nq);

  std::vector<char> keep_distances(descs.size(), 0);
  for (const auto& m : in.methods) {
    if (m.matcher && m.matcher->needsDistances()) std::fill(keep_distances.begin(), keep_distances.end(), 1);
    if (m.descriptors && m.descriptors->size() != descs.size())
      fail("internal: method '{}' has {} defended descriptors for {} descriptors", m.name, m.descriptors->size(), descs.size());
    if (!m.detectors.empty() && m.detectors.size() != descs.size())
      fail("internal: method '{}' has {} detectors for {} descriptors", m.name, m.detectors.size(), descs.size());
    for (std::size_t d = 0; d < m.detectors.size(); ++d) {
      if (m.detectors[d]->needsDistances()) keep_distances[d] = 1;
      if (m.detectors[d]->needsImages() && !in.images)
        fail("the detector of method '{}' looks at query images, so it needs attacks.space: image", m.name);
    }
  }

  ParadigmResult result;
  for (const auto& d : descs) result.descriptors.push_back(d.label);
  for (const auto& m : in.methods) result.methods.push_back(m.name);
  const int first = in.trial_begin, last = in.trial_end < 0 ? in.trials : in.trial_end;
  if (first < 0 || last > in.trials || first > last)
    fail("internal: trial range [{}, {}) outside 0..{}", first, last, in.trials);
  const int count = last - first;
  std::vector<std::vector<std::vector<TrialOutcome>>> per_trial(
      count, std::vector<std::vector<TrialOutcome>>(descs.size(), std::vector<TrialOutcome>(in.methods.size())));

  const char* per_query = std::getenv("ADVPR_PER_QUERY_MATCHING");
  const bool batched = !(per_query && std::string(per_query) == "1");
  std::atomic<int> finished{0};
  std::atomic<long long> attacked_images{0};
  std::mutex progress_mutex;
  parallelFor(count, in.threads, [&](int slot) {
    const int trial = first + slot;
    TrialPlan plan;
    plan.zones = planZones(in.query_position, in.scenario.zones, static_cast<int>(in.scenario.states.size()),
                           in.scenario.zone_allocation, in.seed, trial);
    for (int i = 0; i < nq; ++i) plan.draws.push_back(drawAttack(in, trial, i));
    plan.odometer = odometerReadings(in.query_position, in.scenario.odometry, in.seed, trial);
    AttackedImageCache image_cache(in, trial);
    for (std::size_t d = 0; d < descs.size(); ++d) {
      // A method runs on the descriptor as listed or on its defended copy;
      // the methods on one copy share its attacked matches (common random numbers).
      std::map<const std::vector<DescriptorData>*, std::unique_ptr<AttackedMatchCache>> caches;
      for (std::size_t m = 0; m < in.methods.size(); ++m) {
        const auto* copy = in.methods[m].descriptors;
        const DescriptorData& data = copy ? (*copy)[d] : descs[d];
        auto& cache = caches[copy];
        if (!cache)
          cache = std::make_unique<AttackedMatchCache>(in, data, trial, in.images ? &image_cache : nullptr,
                                                       keep_distances[d], plan.draws, batched);
        per_trial[slot][d][m] = simulate(in, data, d, in.methods[m], plan, *cache, image_cache, trial);
      }
      for (const auto& [copy, cache] : caches) attacked_images += cache->describedImages();
    }
    const int done = ++finished;
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(done, count);
    }
  });

  result.attacked_images = attacked_images;
  result.cells.assign(descs.size(), std::vector<CellResult>(in.methods.size()));
  for (int t = 0; t < count; ++t)
    for (std::size_t d = 0; d < descs.size(); ++d)
      for (std::size_t m = 0; m < in.methods.size(); ++m) {
        auto& cell = result.cells[d][m];
        auto& outcome = per_trial[t][d][m];
        result.steps += static_cast<long long>(outcome.errors.size());
        cell.errors.insert(cell.errors.end(), outcome.errors.begin(), outcome.errors.end());
        cell.trial_steps.push_back(outcome.errors.size());
        cell.trials.push_back(std::move(outcome.metrics));
      }
  return result;
}

}  // namespace advpr
