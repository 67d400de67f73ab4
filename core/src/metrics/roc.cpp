#include <advpr/error.hpp>
#include <advpr/rng.hpp>

#include "metrics/roc.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace advpr::metrics {

namespace {
void check(const std::vector<double>& clean, const std::vector<double>& attacked, const char* what) {
  if (clean.empty() || attacked.empty())
    fail("{} needs clean and attacked scores (got {} clean, {} attacked)", what, clean.size(), attacked.size());
  for (const auto* v : {&clean, &attacked})
    for (double s : *v)
      if (!std::isfinite(s)) fail("{}: a detector score is not finite", what);
}
}  // namespace

std::vector<RocPoint> rocCurve(const std::vector<double>& clean, const std::vector<double>& attacked) {
  check(clean, attacked, "rocCurve");
  // Sorted once, both classes swept together: O(n log n). Counting every score at every
  // threshold was quadratic, and average precision's bootstrap calls this a thousand times.
  std::vector<double> c(clean), a(attacked);
  std::sort(c.begin(), c.end(), std::greater<>());
  std::sort(a.begin(), a.end(), std::greater<>());
  std::vector<double> thresholds;
  thresholds.reserve(c.size() + a.size());
  std::merge(c.begin(), c.end(), a.begin(), a.end(), std::back_inserter(thresholds), std::greater<>());
  thresholds.erase(std::unique(thresholds.begin(), thresholds.end()), thresholds.end());
  std::vector<RocPoint> curve{{thresholds.front(), 0.0, 0.0}};
  curve.reserve(thresholds.size() + 1);
  std::size_t above_clean = 0, above_attacked = 0;
  const auto nc = static_cast<double>(c.size()), na = static_cast<double>(a.size());
  for (double t : thresholds) {
    // Flag scores >= t: the point just below each distinct score (shareAbove(., next)).
    const double next = std::nextafter(t, -INFINITY);
    while (above_clean < c.size() && c[above_clean] > next) ++above_clean;
    while (above_attacked < a.size() && a[above_attacked] > next) ++above_attacked;
    curve.push_back({next, static_cast<double>(above_clean) / nc, static_cast<double>(above_attacked) / na});
  }
  return curve;
}

namespace {
// Index of each score in the ascending distinct `values`.
std::vector<std::size_t> ranksIn(const std::vector<double>& values, const std::vector<double>& scores) {
  std::vector<std::size_t> ranks;
  ranks.reserve(scores.size());
  for (double s : scores)
    ranks.push_back(static_cast<std::size_t>(std::lower_bound(values.begin(), values.end(), s) - values.begin()));
  return ranks;
}
}  // namespace

RankedScores rankScores(const std::vector<double>& clean, const std::vector<double>& attacked) {
  RankedScores r;
  r.values = clean;
  r.values.insert(r.values.end(), attacked.begin(), attacked.end());
  std::sort(r.values.begin(), r.values.end());
  r.values.erase(std::unique(r.values.begin(), r.values.end()), r.values.end());
  r.clean.assign(r.values.size(), 0.0);
  r.attacked.assign(r.values.size(), 0.0);
  for (std::size_t k : ranksIn(r.values, clean)) r.clean[k] += 1;
  for (std::size_t k : ranksIn(r.values, attacked)) r.attacked[k] += 1;
  r.clean_total = static_cast<double>(clean.size());
  r.attacked_total = static_cast<double>(attacked.size());
  return r;
}

double aucOf(const RankedScores& r) {
  // Each attacked score counts the clean ones below it and half those equal
  // (whole and half counts: the sum is exact whatever its order).
  double sum = 0, clean_below = 0;
  for (std::size_t k = 0; k < r.values.size(); ++k) {
    sum += r.attacked[k] * (clean_below + 0.5 * r.clean[k]);
    clean_below += r.clean[k];
  }
  return sum / (r.clean_total * r.attacked_total);
}

double auc(const std::vector<double>& clean, const std::vector<double>& attacked) {
  check(clean, attacked, "auc");
  return aucOf(rankScores(clean, attacked));
}

double averagePrecisionOf(const RankedScores& r) {
  // Precision at each distinct threshold, from the highest down, weighted by
  // the recall it adds (ties flagged together); the rates as rocCurve's points give them.
  double ap = 0, previous_recall = 0, above_clean = 0, above_attacked = 0;
  for (std::size_t k = r.values.size(); k-- > 0;) {
    if (r.clean[k] == 0 && r.attacked[k] == 0) continue;  // a value this resample did not draw
    above_clean += r.clean[k];
    above_attacked += r.attacked[k];
    const double tpr = above_attacked / r.attacked_total, fpr = above_clean / r.clean_total;
    const double tp = tpr * r.attacked_total, fp = fpr * r.clean_total;
    ap += (tpr - previous_recall) * tp / (tp + fp);
    previous_recall = tpr;
  }
  return ap;
}

double averagePrecision(const std::vector<double>& clean, const std::vector<double>& attacked) {
  check(clean, attacked, "averagePrecision");
  return averagePrecisionOf(rankScores(clean, attacked));
}

std::vector<std::pair<double, double>> bootstrapIntervals(const std::vector<double>& clean,
                                                         const std::vector<double>& attacked,
                                                         const std::vector<ScoreStatistic>& statistics, int resamples,
                                                         std::uint64_t seed) {
  check(clean, attacked, "bootstrapInterval");
  const RankedScores all = rankScores(clean, attacked);
  std::vector<std::vector<double>> values(statistics.size());
  if (resamples < 1)
    for (std::size_t s = 0; s < statistics.size(); ++s) values[s].push_back(statistics[s](all));
  const std::vector<std::size_t> clean_rank = ranksIn(all.values, clean), attacked_rank = ranksIn(all.values, attacked);
  RankedScores sample = all;
  for (int r = 0; r < resamples; ++r) {
    Rng rng = Rng::forEvent(seed, 0, 9, static_cast<std::uint64_t>(r));
    std::fill(sample.clean.begin(), sample.clean.end(), 0.0);
    std::fill(sample.attacked.begin(), sample.attacked.end(), 0.0);
    for (std::size_t k = 0; k < clean.size(); ++k) sample.clean[clean_rank[rng.below(clean.size())]] += 1;
    for (std::size_t k = 0; k < attacked.size(); ++k) sample.attacked[attacked_rank[rng.below(attacked.size())]] += 1;
    for (std::size_t s = 0; s < statistics.size(); ++s) values[s].push_back(statistics[s](sample));
  }
  std::vector<std::pair<double, double>> intervals;
  for (auto& v : values) {
    std::sort(v.begin(), v.end());
    auto at = [&](double q) { return v[static_cast<std::size_t>(std::floor(q * (v.size() - 1)))]; };
    intervals.emplace_back(at(0.025), at(0.975));
  }
  return intervals;
}

std::pair<double, double> bootstrapInterval(const std::vector<double>& clean, const std::vector<double>& attacked,
                                            const ScoreStatistic& statistic, int resamples, std::uint64_t seed) {
  return bootstrapIntervals(clean, attacked, {statistic}, resamples, seed).front();
}

std::pair<double, double> aucInterval(const std::vector<double>& clean, const std::vector<double>& attacked,
                                      int resamples, std::uint64_t seed) {
  return bootstrapInterval(clean, attacked, aucOf, resamples, seed);
}

std::pair<double, double> averagePrecisionInterval(const std::vector<double>& clean,
                                                   const std::vector<double>& attacked, int resamples,
                                                   std::uint64_t seed) {
  return bootstrapInterval(clean, attacked, averagePrecisionOf, resamples, seed);
}

std::pair<double, double> proportionInterval(double successes, double n) {
  if (!(n > 0) || successes < 0 || successes > n) fail("proportionInterval: {} of {} is not a proportion", successes, n);
  // Wilson score interval at 95% (z = 1.96): sensible at 0 and n, where the normal one collapses.
  const double z = 1.959963984540054, p = successes / n, z2n = z * z / n;
  const double centre = (p + z2n / 2) / (1 + z2n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2n / (4 * n)) / (1 + z2n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double thresholdForFpr(const std::vector<double>& clean, double fpr) {
  if (clean.empty()) fail("thresholdForFpr needs clean scores");
  if (!(fpr >= 0 && fpr <= 1)) fail("thresholdForFpr: target FPR {} is not in [0, 1]", fpr);
  std::vector<double> c(clean);
  std::sort(c.begin(), c.end(), std::greater<>());
  // Flagging the k highest clean scores (s > t with t = the (k+1)-th) keeps FPR <= fpr.
  const auto k = static_cast<std::size_t>(std::floor(fpr * c.size() + 1e-9));
  if (k >= c.size()) return std::nextafter(c.back(), -INFINITY);
  return c[k];
}

double shareAbove(const std::vector<double>& scores, double threshold) {
  if (scores.empty()) fail("shareAbove of no scores");
  return static_cast<double>(std::count_if(scores.begin(), scores.end(), [&](double s) { return s > threshold; })) /
         static_cast<double>(scores.size());
}

}  // namespace advpr::metrics
