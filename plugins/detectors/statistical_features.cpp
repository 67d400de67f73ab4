#include "statistical_features.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace advpr::claxton {
namespace {

// a / b, or 0 where that divides by zero or is not finite (the published rule).
double ratio(double a, double b) {
  if (b == 0) return 0.0;
  const double r = a / b;
  return std::isfinite(r) ? r : 0.0;
}

// round(i * n / 20) exactly, halves to even (Python's round), kept in [1, n]:
// the 1-based rank of the published percentile threshold i (0.05 i n).
int percentileRank(int i, int n) {
  const long long num = static_cast<long long>(i) * n;
  long long q = num / 20;
  const long long twice_rem = 2 * (num % 20);
  if (twice_rem > 20 || (twice_rem == 20 && q % 2 == 1)) ++q;
  return static_cast<int>(std::clamp<long long>(q, 1, n));
}

// Puts the values of the 1-based ranks ranks[a..b) into place in v[lo, hi).
void selectRanks(std::vector<float>& v, long lo, long hi, const std::vector<int>& ranks, std::size_t a, std::size_t b) {
  if (a >= b || lo >= hi) return;
  const std::size_t mid = (a + b) / 2;
  const long r = ranks[mid] - 1;
  std::nth_element(v.begin() + lo, v.begin() + r, v.begin() + hi);
  selectRanks(v, lo, r, ranks, a, mid);
  selectRanks(v, r + 1, hi, ranks, mid + 1, b);
}

struct MeanSd {
  double mean = 0, sd = 0;
};
template <typename T>
MeanSd populationMeanSd(const std::vector<T>& v) {
  if (v.empty()) return {};
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double ss = 0;
  for (const T& e : v) ss += (static_cast<double>(e) - mean) * (static_cast<double>(e) - mean);
  return {mean, std::sqrt(ss / static_cast<double>(v.size()))};
}

// numpy's median: the middle value, or the mean of the two middle values.
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 == 1 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

// Gradient at the (first) minimum k: its neighbours' mean minus x_k, or its one neighbour minus x_k at an end.
double minimumGradient(const float* x, int n, int k) {
  if (n < 2) return 0.0;
  if (k == 0) return static_cast<double>(x[1]) - x[0];
  if (k == n - 1) return static_cast<double>(x[n - 2]) - x[n - 1];
  return 0.5 * (static_cast<double>(x[k + 1]) + x[k - 1]) - x[k];
}

}  // namespace

std::vector<double> valuesAtRanks(const float* x, int n, const std::vector<int>& ranks) {
  std::vector<float> v(x, x + n);
  selectRanks(v, 0, n, ranks, 0, ranks.size());
  std::vector<double> out;
  out.reserve(ranks.size());
  for (int r : ranks) out.push_back(v[static_cast<std::size_t>(r - 1)]);
  return out;
}

std::array<double, kFeatureCount> statisticalFeatures(const float* x, int n) {
  std::array<double, kFeatureCount> c{};
  if (n < 1) return c;
  const auto [lo, hi] = std::minmax_element(x, x + n);
  const double min = *lo, max = *hi, range = max - min;
  const int k = static_cast<int>(lo - x);  // first minimum, 0-based
  // Every rank the features read, once: 21 percentiles, the 5 smallest and the 5 largest.
  std::vector<int> ranks;
  for (int i = 0; i <= 20; ++i) ranks.push_back(percentileRank(i, n));
  for (int j = 1; j <= 5; ++j) ranks.push_back(std::min(j, n)), ranks.push_back(std::max(n + 1 - j, 1));
  std::sort(ranks.begin(), ranks.end());
  ranks.erase(std::unique(ranks.begin(), ranks.end()), ranks.end());
  const std::vector<double> at = valuesAtRanks(x, n, ranks);
  auto rankValue = [&](int r) { return at[static_cast<std::size_t>(std::lower_bound(ranks.begin(), ranks.end(), r) - ranks.begin())]; };
  auto percentile = [&](int i) { return rankValue(percentileRank(i, n)); };
  auto smallest = [&](int j) { return j <= n ? rankValue(j) : 0.0; };          // s_j; 0 past the end
  auto largest = [&](int j) { return j <= n ? rankValue(n + 1 - j) : 0.0; };   // b_j
  const double mean = std::accumulate(x, x + n, 0.0) / n;
  const double sd = populationMeanSd(std::vector<float>(x, x + n)).sd;
  c[0] = ratio(mean, range);
  c[1] = ratio(sd, range);
  for (int i = 0; i <= 20; ++i) c[2 + i] = ratio(percentile(i), range);
  for (int j = 1; j <= 5; ++j) c[22 + j] = ratio(smallest(j), range), c[27 + j] = ratio(largest(j), range);
  c[33] = ratio(std::accumulate(x, x + n, 0.0), n * range);
  c[34] = max == 0 ? 0.0 : 1.0 - ratio(min, max);
  const double p25 = percentile(5), p50 = percentile(10), p75 = percentile(15);
  c[35] = ratio(p75 - p25, range);
  c[36] = ratio(c[0], p50);
  c[37] = ratio(p75 - p50, p75 - p25);
  // Strict interior local minima x_{i-1} > x_i < x_{i+1}: values and 1-based indices.
  std::vector<double> minima, where;
  for (int i = 1; i + 1 < n; ++i)
    if (x[i - 1] > x[i] && x[i] < x[i + 1]) minima.push_back(x[i]), where.push_back(i + 1);
  c[38] = ratio(populationMeanSd(minima).sd, n);
  c[39] = ratio(populationMeanSd(where).sd, range);
  c[40] = ratio(smallest(2) - smallest(1), range);
  c[41] = ratio(largest(2) - largest(1), range);
  std::vector<double> separation;
  for (std::size_t i = 0; i < minima.size(); ++i)
    separation.push_back(ratio((minima[i] - min) * (where[i] - (k + 1)), n * range));
  if (!separation.empty()) {
    c[42] = populationMeanSd(separation).mean;
    const auto [slo, shi] = std::minmax_element(separation.begin(), separation.end());
    c[43] = *shi - *slo;
  }
  // The median of x over [k - 10, k + 10] (1-based, kept inside the vector).
  const int a = std::max(0, k - 10), b = std::min(n - 1, k + 10);
  const double eps = median(std::vector<double>(x + a, x + b + 1));
  c[44] = ratio(std::abs(eps - min), range);
  c[45] = static_cast<double>(std::count_if(x, x + n, [&](float v) { return v < eps; })) / n;
  c[46] = ratio(smallest(2) - smallest(1), largest(1) - smallest(1));
  c[47] = minimumGradient(x, n, k);
  for (double& v : c)
    if (!std::isfinite(v)) v = 0.0;
  return c;
}

const std::vector<std::string>& featureNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v{"norm_mean", "norm_sd"};
    for (int i = 0; i <= 20; ++i) v.push_back("p" + std::to_string(5 * i));
    for (int j = 1; j <= 5; ++j) v.push_back("smallest" + std::to_string(j));
    for (int j = 1; j <= 5; ++j) v.push_back("largest" + std::to_string(j));
    for (const char* s : {"norm_sum", "norm_range", "norm_iqr", "mean_median_skew", "iqr_skew", "minima_value_sd",
                          "minima_index_sd", "minima_sensitivity", "maxima_sensitivity", "minima_separation_mean",
                          "minima_separation_range", "window_median", "share_under_window_median",
                          "minima_range_ratio", "min_gradient"})
      v.emplace_back(s);
    return v;
  }();
  return names;
}

}  // namespace advpr::claxton
