// Cost of re-scoring one attacked query against a Nordland-sized reference
// (3,576 x 512): the incremental path (only attacked dimensions) versus a
// full pass. Run: build/bin/advpr_bench_matching
#include <advpr/rng.hpp>

#include "../tests/test_support.hpp"
#include "match/reference_index.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <numeric>

using test_support::randomImage;
using test_support::randomMatrix;

namespace {
struct Fixture {
  advpr::FeatureMatrix ref = randomMatrix(3576, 512, 1), query = randomMatrix(64, 512, 2);
  advpr::ReferenceIndex matcher{ref, query, advpr::MatchMetric::Euclidean};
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

// One trial's worth of attacked queries (64 here, each with the given share
// of its 512 dims changed at random places) re-scored one by one, and as one
// batch per 256-reference panel, with each kernel this CPU runs. Reports
// multiply-add pairs per second (k x N per query).
struct Batch {
  std::vector<advpr::FeatureRow> values;
  std::vector<std::vector<int>> locations;
  std::vector<advpr::ReferenceIndex::PerturbedQuery> queries;
  double pairs = 0;
};
Batch makeBatch(int share) {
  auto& f = fixture();
  Batch b;
  advpr::Rng rng(11);
  const int k = share * 512 / 100;
  b.values.resize(64);
  b.locations.resize(64);
  for (int j = 0; j < 64; ++j) {
    b.values[j] = f.query.row(j);
    std::vector<int> all(512);
    std::iota(all.begin(), all.end(), 0);
    for (int i = 511; i > 0; --i) std::swap(all[i], all[rng.below(i + 1)]);
    b.locations[j].assign(all.begin(), all.begin() + k);
    std::sort(b.locations[j].begin(), b.locations[j].end());
    for (int l : b.locations[j]) b.values[j][l] = static_cast<float>(rng.uniform());
    b.queries.push_back({j, b.values[j].data(), &b.locations[j]});
    b.pairs += static_cast<double>(k) * f.ref.rows();
  }
  return b;
}

void BM_PerQuery(benchmark::State& state) {
  auto& f = fixture();
  const Batch b = makeBatch(static_cast<int>(state.range(0)));
  for (auto _ : state)
    for (const auto& q : b.queries) benchmark::DoNotOptimize(f.matcher.perturbed(q.query_index, q.values, *q.locations));
  state.counters["mul_add_pairs_per_s"] = benchmark::Counter(b.pairs, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PerQuery)->Arg(10)->Arg(30)->Arg(50);

void BM_Batched(benchmark::State& state, const char* kernel) {
  auto& f = fixture();
  const Batch b = makeBatch(static_cast<int>(state.range(0)));
  setenv("ADVPR_SIMD", kernel, 1);
  try {
    f.matcher.perturbedBatch(b.queries);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());  // a kernel this CPU does not run
    unsetenv("ADVPR_SIMD");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(f.matcher.perturbedBatch(b.queries));
  unsetenv("ADVPR_SIMD");
  state.counters["mul_add_pairs_per_s"] = benchmark::Counter(b.pairs, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK_CAPTURE(BM_Batched, portable, "portable")->Arg(10)->Arg(30)->Arg(50);
BENCHMARK_CAPTURE(BM_Batched, avx2, "avx2")->Arg(10)->Arg(30)->Arg(50);
BENCHMARK_CAPTURE(BM_Batched, avx512, "avx512")->Arg(10)->Arg(30)->Arg(50);
}  // namespace
