#include "loop/ablation.hpp"

#include <advpr/error.hpp>

#include <atomic>
#include <cmath>
#include <mutex>

namespace advpr {

int ablationJobs(const Manifest& m, int descriptors, int queries) {
  const int groups = m.ablation.choose == AblationGroups::Each ? static_cast<int>(m.attacks.list.size()) + 1 : 2;
  return m.attacks.space == AttackSpace::Image ? m.ablation.trials * queries : descriptors * m.ablation.trials * groups;
}

AblationResult runAblation(const Manifest& m, const Dataset& data, const std::vector<DescriptorData>& descs,
                           const std::vector<AttackEntry>& attacks, const ImageData* images,
                           const std::function<void(int done, int total)>& progress, int job_begin, int job_end) {
  AblationResult r;
  for (const auto& d : descs) r.descriptors.push_back(d.label);
  r.groups.push_back("clean");
  const bool each = m.ablation.choose == AblationGroups::Each;
  if (each)
    for (const auto& a : attacks) r.groups.push_back(a.label);
  else
    r.groups.push_back("random");
  r.fractions = m.ablation.fractions;
  const int nq = static_cast<int>(data.query.size());
  const int ng = static_cast<int>(r.groups.size()), nf = static_cast<int>(r.fractions.size());
  // Samples are stored by job index, so the result does not depend on the
  // thread count. The draw for (trial, group, fraction, query) is the same for
  // every descriptor.
  const int trials = m.ablation.trials;
  auto draw = [&](int trial, int g, int f, int i) {
    return Rng::forEvent(m.seed, trial, kStreamAblation, (static_cast<std::uint64_t>(g) * nf + f) * nq + i);
  };
  auto attackFor = [&](int g, Rng& rng) -> const AttackEntry& {
    return attacks[each ? g - 1 : static_cast<int>(rng.below(attacks.size()))];
  };
  auto errorOf = [&](const Match& match, int i) {
    return static_cast<float>(std::abs(data.reference_position[match.index] - data.query_position[i]));
  };
  const int nd = static_cast<int>(descs.size());
  // Feature space: one job per (descriptor, trial, group), in the order the
  // samples are written. Image space: one job per (trial, query), each
  // attacked image described by every descriptor.
  const int all_jobs = images ? trials * nq : nd * trials * ng;
  const int first = job_begin, last = job_end < 0 ? all_jobs : job_end;
  if (first < 0 || last > all_jobs || first > last)
    fail("internal: ablation jobs [{}, {}) outside 0..{}", first, last, all_jobs);
  const int jobs = last - first;
  std::vector<std::vector<AblationSample>> per_job(jobs);
  std::atomic<int> finished{0};
  std::mutex progress_mutex;
  auto reportProgress = [&] {
    const int done = ++finished;
    if (!progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    progress(done, jobs);
  };
  parallelFor(jobs, m.threads, [&](int slot) {
    const int job = first + slot;
    auto& out = per_job[slot];
    if (images) {
      const int trial = job / nq, i = job % nq;
      for (int d = 0; d < nd; ++d) out.push_back({d, 0, 0, trial, i, errorOf(descs[d].index->clean(i), i)});
      // The query under every (group, fraction), k = (g - 1) * nf + f: one
      // attacked image for every descriptor, unless the attack queries the
      // descriptor: then one per descriptor, each from the same draw.
      const int na = (ng - 1) * nf;
      std::vector<std::vector<cv::Mat>> attacked(nd, std::vector<cv::Mat>(na));
      for (int k = 0; k < na; ++k) {
        const int g = k / nf + 1, f = k % nf;
        for (int d = 0; d < nd; ++d) {
          Rng rng = draw(trial, g, f, i);
          const AttackEntry& attack = attackFor(g, rng);
          attacked[d][k] = d > 0 && !attack.attack->queriesDescriptor()
                               ? attacked[0][k]
                               : attackQueryImage(*images, attack, i, r.fractions[f], rng, &descs[d]);
        }
      }
      // Each descriptor describes its images in batches (describeImages).
      std::vector<std::vector<float>> errors(nd);
      for (int d = 0; d < nd; ++d) {
        std::vector<Rng> rngs;
        for (int k = 0; k < na; ++k)
          rngs.push_back(Rng::forEvent(m.seed, trial, kStreamDefence,
                                       (static_cast<std::uint64_t>(k / nf + 1) * nf + k % nf) * nq + i));
        const FeatureMatrix vectors = describeImages(descs[d], attacked[d], true, rngs);
        for (int k = 0; k < na; ++k) errors[d].push_back(errorOf(descs[d].index->match(vectors.row(k).data()), i));
      }
      for (int k = 0; k < na; ++k)
        for (int d = 0; d < nd; ++d) out.push_back({d, k / nf + 1, k % nf, trial, i, errors[d][k]});
      reportProgress();
      return;
    }
    const int d = job / (trials * ng), trial = job / ng % trials, g = job % ng;
    const auto& desc = descs[d];
    FeatureRow buffer(desc.query.cols());
    if (g == 0) {
      for (int i = 0; i < nq; ++i) out.push_back({d, 0, 0, trial, i, errorOf(desc.index->clean(i), i)});
    } else {
      for (int f = 0; f < nf; ++f)
        for (int i = 0; i < nq; ++i) {
          Rng rng = draw(trial, g, f, i);
          const AttackEntry& attack = attackFor(g, rng);
          buffer = desc.query.row(i);
          out.push_back({d, g, f, trial, i, errorOf(attackAndMatch(desc, nullptr, attack, i, r.fractions[f], rng, buffer), i)});
        }
    }
    reportProgress();
  });
  for (auto& job : per_job) {
    r.samples.insert(r.samples.end(), job.begin(), job.end());
    r.job_samples.push_back(job.size());
  }
  return r;
}

}  // namespace advpr
