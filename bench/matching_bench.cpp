// Cost of re-scoring one attacked query against a Nordland-sized reference
// (3,576 x 512): the incremental path (only attacked dimensions) versus a
// full pass. Run: build/bin/advpr_bench_matching
#include "../tests/test_support.hpp"

#include <advpr/matching.hpp>
#include <advpr/rng.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <numeric>

using test_support::randomImage;
using test_support::randomMatrix;

namespace {
struct Fixture {
  advpr::FeatureMatrix ref = randomMatrix(3576, 512, 1), query = randomMatrix(64, 512, 2);
  advpr::Matcher matcher{ref, query, advpr::MatchMetric::Euclidean};
};
Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_IncrementalRescore(benchmark::State& state) {
  auto& f = fixture();
  const int k = static_cast<int>(state.range(0) * 512 / 100);
  std::vector<int> locations(k);
  std::iota(locations.begin(), locations.end(), 100 - std::min(100, k / 4));
  advpr::FeatureRow q = f.query.row(3);
  for (int l : locations) q[l] = 0.5f;
  for (auto _ : state) benchmark::DoNotOptimize(f.matcher.perturbed(3, q.data(), locations));
  state.SetLabel(std::to_string(state.range(0)) + "% of dims attacked");
}
BENCHMARK(BM_IncrementalRescore)->Arg(10)->Arg(30)->Arg(50);

void BM_FullPass(benchmark::State& state) {
  auto& f = fixture();
  advpr::FeatureRow q = f.query.row(3);
  for (auto _ : state) benchmark::DoNotOptimize(f.matcher.match(q.data()));
}
BENCHMARK(BM_FullPass);
}  // namespace
