#include "loop/ablation.hpp"

#include "loop/attack_match.hpp"

#include <advpr/error.hpp>

#include <algorithm>
#include <atomic>
#include <map>
#include <cmath>
#include <mutex>

namespace advpr {

std::vector<std::string> ablationGroups(const AblationSettings& s) {
  std::vector<std::string> groups{"clean"};
  if (s.ablation.choose == AblationGroups::Each)
    groups.insert(groups.end(), s.attack_labels.begin(), s.attack_labels.end());
  else
    groups.push_back("random");
  return groups;
}

int ablationJobs(const AblationSettings& s, int descriptors, int queries) {
  const int groups = static_cast<int>(ablationGroups(s).size());
  return s.image_space ? s.ablation.trials * queries : descriptors * s.ablation.trials * groups;
}

namespace {

// One ablation's jobs: what every job reads, and how it computes its samples.
struct AblationJobs {
  std::uint64_t seed;
  const Dataset& data;
  const std::vector<DescriptorData>& descs;
  const std::vector<AttackEntry>& attacks;
  const ImageData* images;
  const AblationResult& r;
  bool each;
  int nq, ng, nf, nd, trials;

  // The draw for (trial, group, fraction, query): the same for every descriptor.
  Rng draw(int trial, int g, int f, int i) const {
    return Rng::forEvent(seed, trial, kStreamAblation, (static_cast<std::uint64_t>(g) * nf + f) * nq + i);
  }
  const AttackEntry& attackFor(int g, Rng& rng) const {
    return attacks[each ? g - 1 : static_cast<int>(rng.below(attacks.size()))];
  }
  float errorOf(const Match& match, int i) const {
    return static_cast<float>(std::abs(data.reference_position[match.index] - data.query_position[i]));
  }

  // Image space, job = (trial, query): the query under every (group, fraction),
  // k = (g - 1) * nf + f, one attacked image for every descriptor -- unless the
  // attack queries the descriptor: then one per descriptor, each from the same draw.
  // `ahead`: images attacked before the job ran (attackAhead), by k.
  void imageJob(int job, std::vector<AblationSample>& out, const std::map<int, cv::Mat>* ahead = nullptr) const {
    const int trial = job / nq, i = job % nq;
    for (int d = 0; d < nd; ++d) out.push_back({d, 0, 0, trial, i, errorOf(descs[d].index->clean(i), i)});
    const int na = (ng - 1) * nf;
    std::vector<std::vector<cv::Mat>> attacked(nd, std::vector<cv::Mat>(na));
    for (int k = 0; k < na; ++k) {
      const int g = k / nf + 1, f = k % nf;
      for (int d = 0; d < nd; ++d) {
        Rng rng = draw(trial, g, f, i);
        const AttackEntry& attack = attackFor(g, rng);
        const bool made_ahead = ahead && d == 0 && ahead->count(k);
        if (d > 0 && !attack.attack->queriesDescriptor()) attacked[d][k] = attacked[0][k];
        else if (made_ahead) attacked[d][k] = ahead->at(k);
        else attacked[d][k] = attackQueryImage(*images, attack, i, r.fractions[f], rng, &descs[d]);
      }
    }
    // Each descriptor describes its images in batches (describeImages).
    std::vector<std::vector<float>> errors(nd);
    for (int d = 0; d < nd; ++d) {
      std::vector<Rng> rngs;
      for (int k = 0; k < na; ++k)
        rngs.push_back(Rng::forEvent(seed, trial, kStreamDefence,
                                     (static_cast<std::uint64_t>(k / nf + 1) * nf + k % nf) * nq + i));
      const FeatureMatrix vectors = describeImages(descs[d], attacked[d], true, rngs);
      for (int k = 0; k < na; ++k) errors[d].push_back(errorOf(descs[d].index->match(vectors.row(k).data()), i));
    }
    for (int k = 0; k < na; ++k)
      for (int d = 0; d < nd; ++d) out.push_back({d, k / nf + 1, k % nf, trial, i, errors[d][k]});
  }

  // Image space: the images of jobs [begin, end) whose attack attacks ahead
  // (attacksAhead), attacked in batches from the same draws imageJob makes;
  // per job, by k.
  std::vector<std::map<int, cv::Mat>> attackAhead(int begin, int end) const {
    std::vector<std::map<int, cv::Mat>> ahead(end - begin);
    struct Batch {
      std::vector<int> queries, jobs, ks;
      std::vector<double> fractions;
      std::vector<Rng> rngs;
    };
    std::map<const AttackEntry*, Batch> batches;
    for (int job = begin; job < end; ++job)
      for (int k = 0; k < (ng - 1) * nf; ++k) {
        const int trial = job / nq, i = job % nq, g = k / nf + 1, f = k % nf;
        Rng rng = draw(trial, g, f, i);
        const AttackEntry& attack = attackFor(g, rng);
        if (!attacksAhead(*attack.attack)) continue;
        Batch& b = batches[&attack];
        b.queries.push_back(i), b.jobs.push_back(job), b.ks.push_back(k);
        b.fractions.push_back(r.fractions[f]);
        b.rngs.push_back(rng);
      }
    for (auto& [attack, b] : batches) {
      auto made = attackQueryImages(*images, *attack, b.queries, b.fractions, b.rngs, &descs[0]);
      for (std::size_t j = 0; j < made.size(); ++j) ahead[b.jobs[j] - begin][b.ks[j]] = std::move(made[j]);
    }
    return ahead;
  }
  bool batchesAttacks() const {
    return std::any_of(attacks.begin(), attacks.end(), [](const AttackEntry& a) { return attacksAhead(*a.attack); });
  }

  // Feature space, job = (descriptor, trial, group): every query, clean or at every share.
  void featureJob(int job, std::vector<AblationSample>& out) const {
    const int d = job / (trials * ng), trial = job / ng % trials, g = job % ng;
    const auto& desc = descs[d];
    FeatureRow buffer(desc.query.cols());
    if (g == 0) {
      for (int i = 0; i < nq; ++i) out.push_back({d, 0, 0, trial, i, errorOf(desc.index->clean(i), i)});
      return;
    }
    for (int f = 0; f < nf; ++f)
      for (int i = 0; i < nq; ++i) {
        Rng rng = draw(trial, g, f, i);
        const AttackEntry& attack = attackFor(g, rng);
        buffer = desc.query.row(i);
        out.push_back({d, g, f, trial, i, errorOf(attackAndMatch(desc, nullptr, attack, i, r.fractions[f], rng, buffer), i)});
      }
  }
};

}  // namespace

AblationResult runAblation(const AblationInputs& in, const std::function<void(int done, int total)>& progress,
                           int job_begin, int job_end) {
  const AblationSettings& settings = in.settings;
  const auto& descs = *in.descriptors;
  const auto& attacks = *in.attacks;
  const ImageData* images = in.images;
  AblationResult r;
  for (const auto& d : descs) r.descriptors.push_back(d.label);
  r.groups = ablationGroups(settings);
  const bool each = settings.ablation.choose == AblationGroups::Each;
  if (each && attacks.size() + 1 != r.groups.size())
    fail("internal: {} attacks built for the manifest's {}", attacks.size(), r.groups.size() - 1);
  r.fractions = settings.ablation.fractions;
  const AblationJobs jobs_of{settings.seed, *in.data, descs, attacks, images, r, each,
                             static_cast<int>(in.data->query.size()), static_cast<int>(r.groups.size()),
                             static_cast<int>(r.fractions.size()), static_cast<int>(descs.size()),
                             settings.ablation.trials};
  // Samples are stored by job index, so the result does not depend on the thread count.
  const int all_jobs = images ? jobs_of.trials * jobs_of.nq : jobs_of.nd * jobs_of.trials * jobs_of.ng;
  const int first = job_begin, last = job_end < 0 ? all_jobs : job_end;
  if (first < 0 || last > all_jobs || first > last)
    fail("internal: ablation jobs [{}, {}) outside 0..{}", first, last, all_jobs);
  const int jobs = last - first;
  std::vector<std::vector<AblationSample>> per_job(jobs);
  std::atomic<int> finished{0};
  std::mutex progress_mutex;
  // Attacks that take batches attack a window of jobs at a time before the
  // window's jobs run: the window bounds the images held, and progress
  // still moves every window.
  const bool batched = images && jobs_of.batchesAttacks();
  const int window = batched ? 64 : std::max(jobs, 1);
  for (int start = 0; start < jobs; start += window) {
    const int stop = std::min(jobs, start + window);
    const auto ahead = batched ? jobs_of.attackAhead(first + start, first + stop) : std::vector<std::map<int, cv::Mat>>();
    parallelFor(stop - start, 0, [&](int slot) {
      const int job = start + slot;
      if (images) jobs_of.imageJob(first + job, per_job[job], ahead.empty() ? nullptr : &ahead[slot]);
      else jobs_of.featureJob(first + job, per_job[job]);
      const int done = ++finished;
      if (!progress) return;
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(done, jobs);
    });
  }
  for (auto& job : per_job) {
    r.samples.insert(r.samples.end(), job.begin(), job.end());
    r.job_samples.push_back(job.size());
  }
  return r;
}

}  // namespace advpr
