#include "loop/trial_metric.hpp"

#include <advpr/error.hpp>

#include <algorithm>

namespace advpr {

namespace {
std::vector<TrialMetric>& registered() {
  static std::vector<TrialMetric> metrics;
  return metrics;
}
}  // namespace

void registerTrialMetric(TrialMetric metric) {
  if (metric.name.empty() || !metric.compute) fail("a trial metric needs a name and a function that computes it");
  for (const auto& m : registered())
    if (m.name == metric.name) fail("trial metric '{}' is registered already", metric.name);
  registered().push_back(std::move(metric));
}

void unregisterTrialMetric(const std::string& name) {
  auto& metrics = registered();
  metrics.erase(std::remove_if(metrics.begin(), metrics.end(), [&](const TrialMetric& m) { return m.name == name; }),
                metrics.end());
}

const std::vector<TrialMetric>& trialMetrics() { return registered(); }

}  // namespace advpr
