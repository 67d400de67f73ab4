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

double auc(const std::vector<double>& clean, const std::vector<double>& attacked) {
  check(clean, attacked, "auc");
  std::vector<double> c(clean);
  std::sort(c.begin(), c.end());
  double sum = 0;
  for (double a : attacked) {
    const auto lo = std::lower_bound(c.begin(), c.end(), a), hi = std::upper_bound(c.begin(), c.end(), a);
    sum += static_cast<double>(lo - c.begin()) + 0.5 * static_cast<double>(hi - lo);
  }
  return sum / (static_cast<double>(c.size()) * static_cast<double>(attacked.size()));
}

double averagePrecision(const std::vector<double>& clean, const std::vector<double>& attacked) {
  check(clean, attacked, "averagePrecision");
  // Precision at each distinct threshold, weighted by the recall it adds (ties flagged together).
  double ap = 0, previous_recall = 0;
  for (const auto& point : rocCurve(clean, attacked)) {
    const double tp = point.tpr * static_cast<double>(attacked.size()), fp = point.fpr * static_cast<double>(clean.size());
    if (tp + fp == 0) continue;
    ap += (point.tpr - previous_recall) * tp / (tp + fp);
    previous_recall = point.tpr;
  }
  return ap;
}

std::pair<double, double> bootstrapInterval(const std::vector<double>& clean, const std::vector<double>& attacked,
                                            const ScoreStatistic& statistic, int resamples, std::uint64_t seed) {
  check(clean, attacked, "bootstrapInterval");
  if (resamples < 1) {
    const double a = statistic(clean, attacked);
    return {a, a};
  }
  std::vector<double> values;
  std::vector<double> c(clean.size()), p(attacked.size());
  for (int r = 0; r < resamples; ++r) {
    Rng rng = Rng::forEvent(seed, 0, 9, static_cast<std::uint64_t>(r));
    for (auto& x : c) x = clean[rng.below(clean.size())];
    for (auto& x : p) x = attacked[rng.below(attacked.size())];
    values.push_back(statistic(c, p));
  }
  std::sort(values.begin(), values.end());
  auto at = [&](double q) { return values[static_cast<std::size_t>(std::floor(q * (values.size() - 1)))]; };
  return {at(0.025), at(0.975)};
}

std::pair<double, double> aucInterval(const std::vector<double>& clean, const std::vector<double>& attacked,
                                      int resamples, std::uint64_t seed) {
  return bootstrapInterval(clean, attacked, auc, resamples, seed);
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
