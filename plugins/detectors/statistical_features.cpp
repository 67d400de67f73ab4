#include "statistical_features.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <utility>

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

// A float's bits as an unsigned key that orders as the floats do (negatives flipped whole, positives' sign set).
std::uint32_t orderedKey(float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

// The sum of f(x_i) in eight running partial sums: one long chain of
// dependent additions costs its latency per element, eight interleaved ones
// let the additions overlap (the order differs from a plain loop by rounding
// only, far under float's precision, which the features are kept in).
template <typename T, typename F>
double sumOf(const T* x, std::size_t n, F f) {
  double part[8] = {};
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8)
    for (int j = 0; j < 8; ++j) part[j] += f(static_cast<double>(x[i + j]));
  for (; i < n; ++i) part[0] += f(static_cast<double>(x[i]));
  return ((part[0] + part[1]) + (part[2] + part[3])) + ((part[4] + part[5]) + (part[6] + part[7]));
}

struct MeanSd {
  double mean = 0, sd = 0;
};
template <typename T>
MeanSd populationMeanSd(const std::vector<T>& v) {
  if (v.empty()) return {};
  const double n = static_cast<double>(v.size());
  const double mean = sumOf(v.data(), v.size(), [](double e) { return e; }) / n;
  return {mean, std::sqrt(sumOf(v.data(), v.size(), [mean](double e) { return (e - mean) * (e - mean); }) / n)};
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

std::vector<float> sortedValues(const float* x, int n) {
  std::vector<float> v(x, x + n);
  if (n < 256) {  // the buckets would cost more than the comparisons
    std::sort(v.begin(), v.end());
    return v;
  }
  // LSD radix sort, three passes of 11 bits: no data-dependent branches, so
  // its cost does not hang on the branch predictor (a comparison sort of a
  // new 1,280-d descriptor each step costs several times what it does on
  // the same vector again).
  std::vector<std::uint32_t> keys(static_cast<std::size_t>(n)), scratch(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) keys[static_cast<std::size_t>(i)] = orderedKey(x[i]);
  // The three digits' counts in one pass over the keys, then one scatter per digit.
  std::vector<std::uint32_t> count(3 * 2048);
  for (std::uint32_t k : keys) ++count[k & 2047u], ++count[2048 + ((k >> 11) & 2047u)], ++count[4096 + (k >> 22)];
  for (int digit = 0; digit < 3; ++digit) {
    std::uint32_t* c = count.data() + 2048 * digit;
    std::uint32_t total = 0;
    for (int b = 0; b < 2048; ++b) total += std::exchange(c[b], total);
    const int shift = 11 * digit;
    for (std::uint32_t k : keys) scratch[c[(k >> shift) & 2047u]++] = k;
    keys.swap(scratch);
  }
  for (int i = 0; i < n; ++i) {
    const std::uint32_t k = keys[static_cast<std::size_t>(i)];
    const std::uint32_t u = (k & 0x80000000u) ? (k & 0x7fffffffu) : ~k;
    std::memcpy(&v[static_cast<std::size_t>(i)], &u, sizeof u);
  }
  return v;
}

std::array<double, kFeatureCount> statisticalFeatures(const float* x, int n) {
  std::array<double, kFeatureCount> c{};
  if (n < 1) return c;
  const std::vector<float> sorted = sortedValues(x, n);
  const double min = sorted.front(), max = sorted.back(), range = max - min;
  const int k = static_cast<int>(std::find(x, x + n, sorted.front()) - x);  // first minimum, 0-based
  auto rankValue = [&](int r) { return static_cast<double>(sorted[static_cast<std::size_t>(r - 1)]); };
  auto percentile = [&](int i) { return rankValue(percentileRank(i, n)); };
  auto smallest = [&](int j) { return j <= n ? rankValue(j) : 0.0; };          // s_j; 0 past the end
  auto largest = [&](int j) { return j <= n ? rankValue(n + 1 - j) : 0.0; };   // b_j
  const auto count = static_cast<std::size_t>(n);
  const double sum = sumOf(x, count, [](double v) { return v; }), mean = sum / n;
  const double sd = std::sqrt(sumOf(x, count, [mean](double v) { return (v - mean) * (v - mean); }) / n);
  c[0] = ratio(mean, range);
  c[1] = ratio(sd, range);
  for (int i = 0; i <= 20; ++i) c[2 + i] = ratio(percentile(i), range);
  for (int j = 1; j <= 5; ++j) c[22 + j] = ratio(smallest(j), range), c[27 + j] = ratio(largest(j), range);
  c[33] = ratio(sum, n * range);
  c[34] = max == 0 ? 0.0 : 1.0 - ratio(min, max);
  const double p25 = percentile(5), p50 = percentile(10), p75 = percentile(15);
  c[35] = ratio(p75 - p25, range);
  c[36] = ratio(c[0], p50);
  c[37] = ratio(p75 - p50, p75 - p25);
  // Strict interior local minima x_{i-1} > x_i < x_{i+1}: values and 1-based indices.
  // Written every step and kept where the test holds: no branch on the data.
  std::vector<double> minima(static_cast<std::size_t>(n)), where(static_cast<std::size_t>(n));
  std::size_t m = 0;
  for (int i = 1; i + 1 < n; ++i) {
    minima[m] = x[i], where[m] = i + 1;
    m += static_cast<std::size_t>(x[i - 1] > x[i]) & static_cast<std::size_t>(x[i] < x[i + 1]);
  }
  minima.resize(m), where.resize(m);
  c[38] = ratio(populationMeanSd(minima).sd, n);
  c[39] = ratio(populationMeanSd(where).sd, range);
  c[40] = ratio(smallest(2) - smallest(1), range);
  c[41] = ratio(largest(2) - largest(1), range);
  // |(minimum - min) (index - k)| <= range n: each ratio is finite where range n is not 0.
  if (m > 0 && n * range != 0) {
    std::vector<double> separation(m);
    const double scale = n * range;
    for (std::size_t i = 0; i < m; ++i) separation[i] = (minima[i] - min) * (where[i] - (k + 1)) / scale;
    c[42] = populationMeanSd(separation).mean;
    double lo = separation[0], hi = separation[0];
    for (double e : separation) lo = std::min(lo, e), hi = std::max(hi, e);
    c[43] = hi - lo;
  }
  // The median of x over [k - 10, k + 10] (1-based, kept inside the vector).
  const int a = std::max(0, k - 10), b = std::min(n - 1, k + 10);
  const double eps = median(std::vector<double>(x + a, x + b + 1));
  c[44] = ratio(std::abs(eps - min), range);
  const auto under = std::lower_bound(sorted.begin(), sorted.end(), eps, [](float v, double e) { return v < e; });
  c[45] = static_cast<double>(under - sorted.begin()) / n;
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
