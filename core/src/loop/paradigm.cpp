#include <advpr/error.hpp>
#include <advpr/feature_io.hpp>
#include <advpr/interrupt.hpp>

#include "loop/attack_match.hpp"
#include "loop/memory_probe.hpp"
#include "loop/paradigm.hpp"
#include "loop/trial.hpp"
#include "loop/world.hpp"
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

bool hasDetectorAwareAttack(const std::vector<AttackEntry>& attacks) {
  return std::any_of(attacks.begin(), attacks.end(), [](const AttackEntry& a) { return a.attack->detectorAware(); });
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
                 odometerReadings(in.query_position, in.query_odometry, in.scenario.odometry, in.truth_key, trial),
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
  parallelFor(count, 0, [&](int slot) {  // the run's ThreadLimit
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