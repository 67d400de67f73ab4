// Cost of a detector's evaluation statistics: ROC-AUC and average precision
// with their 1,000-resample bootstrap intervals, as the detector evaluation
// computes them for each group (one set of resamples for both), on scores
// with ties. bench/detector_metrics_vs_sklearn.py sets it beside
// scikit-learn's roc_auc_score + average_precision_score on the same
// bootstrap. Run: build/bin/advpr_bench_roc
#include <advpr/rng.hpp>

#include "metrics/roc.hpp"

#include <benchmark/benchmark.h>

#include <cmath>

namespace m = advpr::metrics;

namespace {
// n clean and n attacked scores, rounded to 1/100 so that ties occur as a detector's discrete scores give them.
std::pair<std::vector<double>, std::vector<double>> scores(int n) {
  advpr::Rng rng(1);
  std::vector<double> clean, attacked;
  for (int k = 0; k < n; ++k) clean.push_back(std::round(100 * rng.uniform()) / 100);
  for (int k = 0; k < n; ++k) attacked.push_back(std::round(100 * (0.3 + 0.7 * rng.uniform())) / 100);
  return {clean, attacked};
}

void BM_BootstrapAucAndAveragePrecision(benchmark::State& state) {
  const auto [clean, attacked] = scores(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(m::auc(clean, attacked));
    benchmark::DoNotOptimize(m::averagePrecision(clean, attacked));
    benchmark::DoNotOptimize(m::bootstrapIntervals(clean, attacked, {m::aucOf, m::averagePrecisionOf}, 1000, 7));
  }
  state.counters["n_per_class"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_BootstrapAucAndAveragePrecision)->Arg(200)->Arg(2000)->Unit(benchmark::kMillisecond);

void BM_RocCurve(benchmark::State& state) {
  const auto [clean, attacked] = scores(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(m::rocCurve(clean, attacked));
}
BENCHMARK(BM_RocCurve)->Arg(200)->Arg(2000)->Unit(benchmark::kMicrosecond);
}  // namespace
