#include <advpr/error.hpp>

#include "metrics/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace advpr::metrics {

namespace {
void requireNonEmpty(std::size_t n, const char* what) {
  if (n == 0) fail("metric {} of an empty sequence is undefined", what);
}
}  // namespace

std::vector<double> alongTrackErrors(const std::vector<double>& estimated, const std::vector<double>& truth) {
  if (estimated.size() != truth.size())
    fail("alongTrackErrors: {} estimates but {} true positions", estimated.size(), truth.size());
  std::vector<double> out(estimated.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = std::abs(estimated[i] - truth[i]);
  return out;
}

double mean(const std::vector<double>& values) {
  requireNonEmpty(values.size(), "mean");
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

double median(std::vector<double> values) {
  requireNonEmpty(values.size(), "median");
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const double upper = values[mid];
  if (values.size() % 2) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + mid);
  return 0.5 * (lower + upper);
}

double max(const std::vector<double>& values) {
  requireNonEmpty(values.size(), "max");
  return *std::max_element(values.begin(), values.end());
}

double share(const std::vector<bool>& flags) {
  requireNonEmpty(flags.size(), "share");
  return static_cast<double>(std::count(flags.begin(), flags.end(), true)) / static_cast<double>(flags.size());
}

int longestRun(const std::vector<bool>& flags) {
  int best = 0, run = 0;
  for (bool f : flags) {
    run = f ? run + 1 : 0;
    best = std::max(best, run);
  }
  return best;
}

double recallAt(const std::vector<double>& errors, double tolerance) {
  requireNonEmpty(errors.size(), "recall");
  const auto hits = std::count_if(errors.begin(), errors.end(), [&](double e) { return e <= tolerance; });
  return static_cast<double>(hits) / static_cast<double>(errors.size());
}

bool lossOfVehicle(double attacked_share, double threshold) { return attacked_share > threshold; }

std::vector<double> completedShare(const std::vector<double>& attacked_shares,
                                   const std::vector<double>& thresholds) {
  requireNonEmpty(attacked_shares.size(), "completedShare");
  std::vector<double> out;
  for (double t : thresholds) {
    const auto completed = std::count_if(attacked_shares.begin(), attacked_shares.end(),
                                         [&](double s) { return !lossOfVehicle(s, t); });
    out.push_back(static_cast<double>(completed) / static_cast<double>(attacked_shares.size()));
  }
  return out;
}

}  // namespace advpr::metrics
