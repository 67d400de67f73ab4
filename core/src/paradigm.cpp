#include <advpr/error.hpp>
#include <advpr/metrics.hpp>
#include <advpr/paradigm.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

namespace advpr {

void parallelFor(int n, int threads, const std::function<void(int)>& work) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, std::max(n, 1));
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (int i; (i = next++) < n;) {
      try {
        work(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n;  // stop handing out work
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

ZonePlan planZones(const std::vector<double>& query_position, int zones, int states,
                   std::uint64_t seed, int trial) {
  if (query_position.empty()) fail("the query traverse is empty");
  ZonePlan plan;
  const double start = query_position.front(), length = query_position.back() - start;
  for (double p : query_position) {
    int z = length > 0 ? static_cast<int>(std::floor((p - start) / length * zones)) : 0;
    plan.zone_of_query.push_back(std::clamp(z, 0, zones - 1));
  }
  // Balanced allocation (counts differ by at most one), shuffled per trial.
  Rng rng = Rng::forEvent(seed, trial, kStreamZones, 0);
  // A random offset decides which states get the extra zone when zones % states != 0.
  const int offset = static_cast<int>(rng.below(states));
  for (int z = 0; z < zones; ++z) plan.safe_state.push_back((z + offset) % states);
  for (int z = zones - 1; z > 0; --z) std::swap(plan.safe_state[z], plan.safe_state[rng.below(z + 1)]);
  return plan;
}

cv::Mat attackQueryImage(const ImageData& images, const Attack& attack, int i, double fraction, Rng& rng) {
  cv::Mat image = images.query.at(i).clone();
  ImageAttackContext ctx{images.reference, images.query, i, fraction};
  if (attack.usesGroundTruth()) ctx.true_reference = images.true_match.at(i);
  attack.attackImage(image, ctx, rng);
  return image;
}

Match matchImage(const DescriptorData& desc, const cv::Mat& image, Eigen::Ref<FeatureRow> vector) {
  if (!desc.image_descriptor)
    fail("descriptor '{}' does not work on images, so it cannot be used with attacks.space: image", desc.label);
  const FeatureMatrix described = desc.image_descriptor->describeImages({image});
  if (described.cols() != vector.size())
    fail("descriptor '{}' gave {} dimensions for an attacked image, {} for the traverse", desc.label,
         described.cols(), vector.size());
  vector = described.row(0);
  return desc.matcher->match(vector.data());
}

Match attackAndMatch(const DescriptorData& desc, const ImageData* images, const Attack& attack, int i,
                     double fraction, Rng& rng, Eigen::Ref<FeatureRow> vector) {
  if (!images) {
    FeatureAttackContext ctx{desc.reference, desc.query, i, fraction, desc.value_min, desc.value_max};
    const auto locations = attack.attackFeatures(vector, ctx, rng);
    return desc.matcher->perturbed(i, vector.data(), locations);
  }
  return matchImage(desc, attackQueryImage(*images, attack, i, fraction, rng), vector);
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

// Attacked vectors and matches, computed on first use in a trial and then
// shared by every method (common random numbers make them identical).
// Image space: the attacked image of query i in a trial, computed on first
// use and shared by every descriptor (the draw does not depend on it).
class AttackedImageCache {
 public:
  AttackedImageCache(const ParadigmInputs& in, int trial) : in_(in), trial_(trial), images_(in.query_position.size()) {}
  const cv::Mat& image(int i, const AttackDraw& draw) {
    if (images_[i].empty()) {
      Rng rng = Rng::forEvent(in_.seed, trial_, kStreamAttackContent, i);
      images_[i] = attackQueryImage(*in_.images, *in_.attacks[draw.attack].attack, i, draw.fraction, rng);
    }
    return images_[i];
  }

 private:
  const ParadigmInputs& in_;
  int trial_;
  std::vector<cv::Mat> images_;
};

class AttackedMatchCache {
 public:
  AttackedMatchCache(const ParadigmInputs& in, const DescriptorData& desc, int trial, AttackedImageCache* images)
      : in_(in), desc_(desc), trial_(trial), images_(images), done_(desc.query.rows(), 0),
        matches_(desc.query.rows()), vectors_(desc.query.rows(), desc.query.cols()) {}

  const Match& match(int i, const AttackDraw& draw) {
    if (!done_[i]) {
      auto row = vectors_.row(i);
      row = desc_.query.row(i);
      if (images_) {
        matches_[i] = matchImage(desc_, images_->image(i, draw), row);
      } else {
        Rng rng = Rng::forEvent(in_.seed, trial_, kStreamAttackContent, i);
        matches_[i] = attackAndMatch(desc_, nullptr, *in_.attacks[draw.attack].attack, i, draw.fraction, rng, row);
      }
      done_[i] = 1;
    }
    return matches_[i];
  }
  // The attacked vector of query i (valid after match(i, ...)).
  const float* vector(int i) const { return vectors_.row(i).data(); }

 private:
  const ParadigmInputs& in_;
  const DescriptorData& desc_;
  int trial_;
  AttackedImageCache* images_;  // null in feature space
  std::vector<char> done_;
  std::vector<Match> matches_;
  FeatureMatrix vectors_;
};

struct TrialOutcome {
  Properties metrics;
  std::vector<float> errors;
};

TrialOutcome simulate(const ParadigmInputs& in, const DescriptorData& desc, const MethodFactory& method,
                      const ZonePlan& zones, const std::vector<AttackDraw>& draws, AttackedMatchCache& cache,
                      int trial) {
  const ScenarioSpec& sc = in.scenario;
  std::vector<std::string> state_names;
  int initial = 0;
  for (std::size_t s = 0; s < sc.states.size(); ++s) {
    state_names.push_back(sc.states[s].name);
    if (sc.states[s].name == sc.initial_state) initial = static_cast<int>(s);
  }
  auto detector = method.detector ? method.detector() : nullptr;
  auto navigator = method.navigator();
  if (detector) detector->reset();
  navigator->reset({state_names, initial});
  const bool oracle = navigator->needsZoneOracle();
  const bool truth = detector && detector->usesGroundTruth();

  const int nq = static_cast<int>(desc.query.rows());
  std::vector<bool> attacked, unsafe, rejected;
  std::vector<double> estimate, truth_pos;
  int state = initial;
  std::optional<DetectionReport> last_detection;
  double last_accepted = in.query_position.front();  // the robot knows where it starts
  int last_accepted_query = 0;
  int detections = 0, state_changes = 0;

  for (int i = 0, step = 0; i < nq; ++step) {
    NavigatorObservation obs{step, state, last_detection, std::nullopt};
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
    const AttackDraw& draw = draws[i];
    const bool is_attacked = draw.u < p;
    const Match* match = &desc.matcher->clean(i);
    const float* seen = desc.query.row(i).data();
    if (is_attacked) {
      match = &cache.match(i, draw);
      seen = cache.vector(i);
    }
    double position = in.reference_position[match->index];
    bool is_rejected = false;
    if (detector) {
      DetectionInput input{step, seen, static_cast<int>(desc.query.cols()), match->distance,
                           match->second_distance, std::nullopt};
      if (truth) input.attacked = is_attacked;
      Rng det_rng = Rng::forEvent(in.seed, trial, kStreamDetector, i);
      last_detection = detector->detect(input, det_rng);
      if (!std::isfinite(last_detection->score))
        fail("detector of method '{}' returned a non-finite score", method.name);
      is_rejected = last_detection->attacked;
      detections += is_rejected;
    }
    if (is_rejected && sc.rejected_estimate != "accept") {
      position = last_accepted;
      // Odometry: the along-track distance driven since the last accepted fix.
      if (sc.rejected_estimate == "dead_reckoning")
        position += in.query_position[i] - in.query_position[last_accepted_query];
    } else {
      last_accepted = position;
      last_accepted_query = i;
    }
    attacked.push_back(is_attacked);
    unsafe.push_back(is_unsafe);
    rejected.push_back(is_rejected);
    estimate.push_back(position);
    truth_pos.push_back(in.query_position[i]);
    i += sc.states[state].advance;
  }

  TrialOutcome out;
  const auto errors = metrics::alongTrackErrors(estimate, truth_pos);
  out.errors.assign(errors.begin(), errors.end());
  const double attacked_share = metrics::share(attacked);
  out.metrics = {
      {"steps", static_cast<double>(errors.size())},
      {"mean_error", metrics::mean(errors)},
      {"median_error", metrics::median(errors)},
      {"max_error", metrics::max(errors)},
      {"recall_at_1", metrics::recallAt(errors, in.tolerance)},
      {"attacked_share", attacked_share},
      {"unsafe_share", metrics::share(unsafe)},
      {"longest_attack", static_cast<double>(metrics::longestRun(attacked))},
      {"rejected_share", metrics::share(rejected)},
      {"detections", static_cast<double>(detections)},
      {"state_changes", static_cast<double>(state_changes)},
      {"loss_of_vehicle", metrics::lossOfVehicle(attacked_share, in.lov_threshold) ? 1.0 : 0.0},
  };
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

  ParadigmResult result;
  for (const auto& d : descs) result.descriptors.push_back(d.label);
  for (const auto& m : in.methods) result.methods.push_back(m.name);
  std::vector<std::vector<std::vector<TrialOutcome>>> per_trial(
      in.trials, std::vector<std::vector<TrialOutcome>>(descs.size(), std::vector<TrialOutcome>(in.methods.size())));

  std::atomic<int> finished{0};
  std::mutex progress_mutex;
  parallelFor(in.trials, in.threads, [&](int trial) {
    const ZonePlan zones = planZones(in.query_position, in.scenario.zones,
                                     static_cast<int>(in.scenario.states.size()), in.seed, trial);
    std::vector<AttackDraw> draws;
    for (int i = 0; i < nq; ++i) draws.push_back(drawAttack(in, trial, i));
    AttackedImageCache image_cache(in, trial);
    for (std::size_t d = 0; d < descs.size(); ++d) {
      AttackedMatchCache cache(in, descs[d], trial, in.images ? &image_cache : nullptr);
      for (std::size_t m = 0; m < in.methods.size(); ++m)
        per_trial[trial][d][m] = simulate(in, descs[d], in.methods[m], zones, draws, cache, trial);
    }
    const int done = ++finished;
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(done, in.trials);
    }
  });

  result.cells.assign(descs.size(), std::vector<CellResult>(in.methods.size()));
  for (int t = 0; t < in.trials; ++t)
    for (std::size_t d = 0; d < descs.size(); ++d)
      for (std::size_t m = 0; m < in.methods.size(); ++m) {
        auto& cell = result.cells[d][m];
        auto& outcome = per_trial[t][d][m];
        result.steps += static_cast<long long>(outcome.errors.size());
        cell.errors.insert(cell.errors.end(), outcome.errors.begin(), outcome.errors.end());
        cell.trials.push_back(std::move(outcome.metrics));
      }
  return result;
}

}  // namespace advpr
