#include <advpr/error.hpp>
#include <advpr/feature_io.hpp>
#include <advpr/interrupt.hpp>

#include "loop/memory_probe.hpp"
#include "loop/paradigm.hpp"
#include "loop/trial.hpp"
#include "metrics/metrics.hpp"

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
  setup.metric = enumName(desc.index ? desc.index->metric() : MatchMetric::Euclidean);
  return setup;
}

namespace {

// "attack 'flat-noise' (plugin flat, libadvpr_attack_flat.so)"
std::string attackOrigin(const AttackEntry& entry) {
  return fmt::format("attack '{}' (plugin {}{})", entry.label, entry.plugin,
                     entry.library.empty() ? "" : ", " + entry.library);
}

// What an attack returned where it enters the loop: locations inside the
// vector and every value finite (a NaN would match no reference at all and
// index the positions with -1). `locations` null: checked after the defence.
void checkAttackedRow(const AttackEntry& entry, const DescriptorData& desc, int i, const Eigen::Ref<FeatureRow>& vector,
                      const std::vector<int>* locations) {
  const int dim = static_cast<int>(vector.size());
  if (locations)
    for (int loc : *locations)
      if (loc < 0 || loc >= dim)
        fail("{} on query {} of descriptor '{}': returned location {}, outside the vector's 0..{}", attackOrigin(entry), i,
             desc.label, loc, dim - 1);
  for (int k = 0; k < dim; ++k)
    if (!std::isfinite(vector[k]))
      fail("{} on query {} of descriptor '{}': {} {} at dimension {}; every value must stay finite",
           attackOrigin(entry), i, desc.label, locations ? "wrote" : "then the descriptor's defence gave", vector[k], k);
}

}  // namespace

std::vector<cv::Mat> attackQueryImages(const ImageData& images, const AttackEntry& entry,
                                       const std::vector<int>& queries, const std::vector<double>& fractions,
                                       std::vector<Rng>& rngs, const DescriptorData* target) {
  const Attack& attack = *entry.attack;
  if (fractions.size() != queries.size() || rngs.size() != queries.size())
    fail("internal: {} queries to attack with {} fractions and {} random streams", queries.size(), fractions.size(),
         rngs.size());
  if (attack.queriesDescriptor() && !target) fail("internal: an attack that queries the descriptor was run without one");
  const std::size_t batch = static_cast<std::size_t>(std::max(1, attack.imageBatchSize()));
  std::vector<cv::Mat> attacked;
  attacked.reserve(queries.size());
  for (std::size_t begin = 0; begin < queries.size(); begin += batch) {
    const std::size_t end = std::min(queries.size(), begin + batch);
    std::vector<cv::Mat> part;
    std::vector<ImageAttackContext> contexts;
    for (std::size_t j = begin; j < end; ++j) {
      const int i = queries[j];
      part.push_back(images.query.at(i).clone());
      contexts.push_back({images.reference, images.query, i, fractions[j]});
      if (attack.usesGroundTruth()) contexts.back().true_reference = images.true_match.at(i);
      if (attack.queriesDescriptor())
        contexts.back().describe = [target](const cv::Mat& im, bool through_defence, Rng& r) {
          return describeImage(*target, im, through_defence, r);
        };
    }
    std::vector<Rng> streams(rngs.begin() + begin, rngs.begin() + end);
    if (part.size() == 1) attack.attackImage(part[0], contexts[0], streams[0]);
    else attack.attackImages(part, contexts, streams);
    if (part.size() != end - begin)
      fail("{}: returned {} images for a batch of {}", attackOrigin(entry), part.size(), end - begin);
    for (std::size_t j = begin; j < end; ++j) {
      const cv::Mat& clean = images.query.at(queries[j]);
      const cv::Mat& image = part[j - begin];
      if (image.size() != clean.size() || image.type() != clean.type())
        fail("{} on query {}{}: returned a {}x{} image of type {} for its {}x{} image of type {}; an image attack must "
             "keep the image's size and type", attackOrigin(entry), queries[j],
             target ? fmt::format(" of descriptor '{}'", target->label) : std::string(), image.cols, image.rows,
             image.type(), clean.cols, clean.rows, clean.type());
      attacked.push_back(image);
      rngs[j] = streams[j - begin];  // each caller's stream goes on after the attack's draws
    }
  }
  return attacked;
}

bool attacksAhead(const Attack& attack) { return attack.imageBatchSize() > 1 && !attack.queriesDescriptor(); }

cv::Mat attackQueryImage(const ImageData& images, const AttackEntry& entry, int i, double fraction, Rng& rng,
                         const DescriptorData* target) {
  std::vector<Rng> rngs{rng};
  cv::Mat attacked = attackQueryImages(images, entry, {i}, {fraction}, rngs, target).front();
  rng = rngs[0];
  return attacked;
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
    if (!part.allFinite())
      checkFinite(part, fmt::format("descriptor '{}' on attacked images {}..{} (rows of this batch)", desc.label, begin,
                                    end - 1));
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
  return desc.index->match(vector.data(), distances);
}

std::vector<int> attackFeatureRow(const DescriptorData& desc, const AttackEntry& entry, int i, double fraction, Rng& rng,
                                  Eigen::Ref<FeatureRow> vector) {
  const Attack& attack = *entry.attack;
  FeatureAttackContext ctx{desc.attackableReference(), desc.attackableQuery(), i, fraction, desc.value_min,
                           desc.value_max};
  if (!desc.hasFeatureDefence()) {
    auto locations = attack.attackFeatures(vector, ctx, rng);
    checkAttackedRow(entry, desc, i, vector, &locations);
    return locations;
  }
  vector = desc.undefended_query.row(i);
  auto written = attack.attackFeatures(vector, ctx, rng);
  checkAttackedRow(entry, desc, i, vector, &written);
  desc.defence->transformFeatures(vector, rng);
  checkAttackedRow(entry, desc, i, vector, nullptr);  // after the defence: the defence's doing
  std::vector<int> changed;
  for (int k = 0; k < vector.size(); ++k)
    if (vector[k] != desc.query(i, k)) changed.push_back(k);
  return changed;
}

Match attackAndMatch(const DescriptorData& desc, const ImageData* images, const AttackEntry& attack, int i,
                     double fraction, Rng& rng, Eigen::Ref<FeatureRow> vector, float* distances) {
  if (!images) {
    const auto locations = attackFeatureRow(desc, attack, i, fraction, rng, vector);
    return desc.index->perturbed(i, vector.data(), locations, distances);
  }
  const cv::Mat attacked = attackQueryImage(*images, attack, i, fraction, rng, &desc);
  return matchImage(desc, attacked, vector, rng, distances);
}


namespace {

// The inputs checked; returns, per descriptor, whether some method reads distance rows.
std::vector<char> checkedInputs(const ParadigmInputs& in) {
  if (!in.descriptors || in.descriptors->empty()) fail("the paradigm needs at least one descriptor");
  if (in.attacks.empty()) fail("the paradigm needs at least one attack");
  if (in.methods.empty()) fail("the paradigm needs at least one method");
  const auto& descs = *in.descriptors;
  const auto nq = static_cast<Eigen::Index>(in.query_position.size());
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
  return keep_distances;
}

// What a trial's every method and descriptor shares: zones, odometry, true motion, attack draws.
TrialPlan trialPlan(const ParadigmInputs& in, int trial) {
  TrialPlan plan{planZones(in.query_position, in.scenario.zones, static_cast<int>(in.scenario.states.size()),
                           in.scenario.zone_allocation, in.truth_key, trial),
                 {},
                 odometerReadings(in.query_position, in.scenario.odometry, in.truth_key, trial),
                 TrueMotion(in.scenario.motion, in.truth_key, trial)};
  for (int i = 0; i < static_cast<int>(in.query_position.size()); ++i) plan.draws.push_back(drawAttack(in, trial, i));
  return plan;
}

using TrialOutcomes = std::vector<std::vector<std::vector<TrialOutcome>>>;  // [trial][descriptor][method]

// One trial of every descriptor and method.
struct TrialCells {
  const ParadigmInputs& in;
  const std::vector<char>& keep_distances;
  bool batched;
  int trial;
  const TrialPlan& plan;
  long long attacked_images = 0, images_attacked = 0;

  TrialCells(const ParadigmInputs& i, const std::vector<char>& keep, bool b, int t, const TrialPlan& p)
      : in(i), keep_distances(keep), batched(b), trial(t), plan(p) {}

  // [descriptor][method]; `traces` (optional, the same shape) receives every plugin output.
  std::vector<std::vector<TrialOutcome>> run(std::vector<std::vector<PluginTrace>>* traces) {
    const auto& descs = *in.descriptors;
    std::vector<std::vector<TrialOutcome>> out(descs.size(), std::vector<TrialOutcome>(in.methods.size()));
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
        out[d][m] = runTrial(in, data, d, in.methods[m], plan, *cache, image_cache, trial,
                             traces ? &(*traces)[d][m] : nullptr);
      }
      for (const auto& [copy, cache] : caches) attacked_images += cache->describedImages();
    }
    images_attacked += image_cache.madeImages();
    return out;
  }
};

// The outcomes in trial order, cell by cell.
void collect(TrialOutcomes& per_trial, ParadigmResult& result, std::size_t descriptors, std::size_t methods) {
  result.cells.assign(descriptors, std::vector<CellResult>(methods));
  for (auto& trial : per_trial)
    for (std::size_t d = 0; d < descriptors; ++d)
      for (std::size_t m = 0; m < methods; ++m) {
        auto& cell = result.cells[d][m];
        auto& outcome = trial[d][m];
        result.steps += static_cast<long long>(outcome.errors.size());
        cell.errors.insert(cell.errors.end(), outcome.errors.begin(), outcome.errors.end());
        cell.trial_steps.push_back(outcome.errors.size());
        cell.trials.push_back(std::move(outcome.metrics));
      }
}

}  // namespace

ParadigmResult runParadigm(const ParadigmInputs& in, const std::function<void(int, int)>& progress) {
  const std::vector<char> keep_distances = checkedInputs(in);
  const auto& descs = *in.descriptors;
  ParadigmResult result;
  for (const auto& d : descs) result.descriptors.push_back(d.label);
  for (const auto& m : in.methods) result.methods.push_back(m.name);
  const int first = in.trial_begin, last = in.trial_end < 0 ? in.trials : in.trial_end;
  if (first < 0 || last > in.trials || first > last)
    fail("internal: trial range [{}, {}) outside 0..{}", first, last, in.trials);
  const int count = last - first;
  TrialOutcomes per_trial(count, std::vector<std::vector<TrialOutcome>>(descs.size(), std::vector<TrialOutcome>(in.methods.size())));

  const char* per_query = std::getenv("ADVPR_PER_QUERY_MATCHING");
  const bool batched = !(per_query && std::string(per_query) == "1");
  std::atomic<int> finished{0};
  std::atomic<long long> attacked_images{0}, images_attacked{0};
  std::mutex progress_mutex;
  // The memory probe runs in the unit that starts the run: its first trial
  // once before any other, and again in order among the others.
  const int probe = first == 0 && count > 0 ? first : -1;
  std::vector<std::vector<PluginTrace>> fresh, in_order;
  if (probe >= 0) {
    fresh.assign(descs.size(), std::vector<PluginTrace>(in.methods.size()));
    in_order = fresh;
    const TrialPlan plan = trialPlan(in, probe);
    TrialCells(in, keep_distances, batched, probe, plan).run(&fresh);
  }
  parallelFor(count, in.threads, [&](int slot) {
    const int trial = first + slot;
    const TrialPlan plan = trialPlan(in, trial);
    TrialCells cells(in, keep_distances, batched, trial, plan);
    per_trial[slot] = cells.run(trial == probe ? &in_order : nullptr);
    attacked_images += cells.attacked_images;
    images_attacked += cells.images_attacked;
    const int done = ++finished;
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(done, count);
    }
  });
  if (probe >= 0) checkNoMemory(in, probe, fresh, in_order);
  result.attacked_images = attacked_images;
  result.images_attacked = images_attacked;
  collect(per_trial, result, descs.size(), in.methods.size());
  return result;
}

}  // namespace advpr