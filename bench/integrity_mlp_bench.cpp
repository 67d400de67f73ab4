// Claxton et al.'s integrity MLP (plugins/detectors/claxton_integrity.cpp):
// the time to train it and the time it adds to a loop step.
//
//   advpr_bench_integrity_mlp train EXAMPLES EPOCHS     seconds to train on EXAMPLES random 192-feature rows
//   advpr_bench_integrity_mlp score REFERENCES DIM      microseconds per step: 192 features + the network
//
// train: the published network and optimiser (batch 8, Adam at 1e-5) through
// LearnedDetector::train, the rows drawn from a fixed seed, half labelled
// wrong; prints "train N examples x E epochs: S s". score: a trained model
// scores random steps (a distance row of REFERENCES, DIM-d query and map),
// as detect() does in the loop; prints "score R refs, D-d: U us/step".
// bench/integrity_mlp_vs_torch.py runs both against PyTorch eager
// (docs/performance.md).
#include <advpr/learned_detector.hpp>
#include <advpr/rng.hpp>

#include "plugin/registry.hpp"

#include <chrono>
#include <filesystem>
#include <iostream>

namespace {

using Clock = std::chrono::steady_clock;

std::unique_ptr<advpr::Detector> monitor(advpr::Registry& registry, int epochs) {
  const auto* plugin = registry.find(advpr::PluginKind::Detector, "claxton_integrity");
  if (!plugin) advpr::fail("claxton_integrity is not built (it needs LibTorch)");
  return registry.create<advpr::Detector>(
      "claxton_integrity", advpr::Params::resolve(plugin->info.params, {{"epochs", std::int64_t{epochs}}}, "bench"));
}

advpr::FeatureMatrix randomRows(int rows, int cols, std::vector<int>& labels) {
  advpr::Rng rng(7);
  advpr::FeatureMatrix x(rows, cols);
  for (int r = 0; r < rows; ++r) {
    labels.push_back(r % 2);
    for (int k = 0; k < cols; ++k) x(r, k) = static_cast<float>(rng.normal() + 0.3 * (r % 2) * (k % 3 == 0));
  }
  return x;
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc != 4) {
    std::cerr << "usage: advpr_bench_integrity_mlp train EXAMPLES EPOCHS | score REFERENCES DIM\n";
    return 2;
  }
  const std::string mode = argv[1];
  const int a = std::stoi(argv[2]), b = std::stoi(argv[3]);
  advpr::Registry registry;
  registry.loadDefault();
  const auto model = std::filesystem::temp_directory_path() / "advpr-bench-integrity-mlp.yml";
  std::vector<int> labels;
  if (mode == "train") {
    auto d = monitor(registry, b);
    auto& learned = dynamic_cast<advpr::LearnedDetector&>(*d);
    const auto x = randomRows(a, 192, labels);
    const auto t0 = Clock::now();
    learned.train(x, labels, 1, {{"key", "bench"}}, model);
    std::cout << "train " << a << " examples x " << b << " epochs: "
              << std::chrono::duration<double>(Clock::now() - t0).count() << " s\n";
    return 0;
  }
  if (mode != "score") advpr::fail("mode '{}' is neither train nor score", mode);
  auto d = monitor(registry, 1);
  auto& learned = dynamic_cast<advpr::LearnedDetector&>(*d);
  advpr::FeatureMatrix map(a, b);
  advpr::Rng rng(3);
  for (int r = 0; r < a; ++r)
    for (int k = 0; k < b; ++k) map(r, k) = static_cast<float>(rng.uniform());
  advpr::DetectorSetup setup;
  setup.reference = &map;
  learned.fit(setup);
  learned.train(randomRows(64, 192, labels), labels, 1, {{"key", "bench"}}, model);
  std::vector<float> query(static_cast<std::size_t>(b)), row(static_cast<std::size_t>(a));
  for (auto& v : query) v = static_cast<float>(rng.uniform());
  for (auto& v : row) v = static_cast<float>(rng.uniform());
  advpr::DetectionInput in;
  in.query = query.data(), in.dim = b, in.distances = row.data(), in.reference_count = a;
  const int steps = 2000;
  double sink = 0;
  const auto t0 = Clock::now();
  for (int s = 0; s < steps; ++s) {
    in.matched_reference = s % a;
    sink += d->detect(in, rng).score;
  }
  const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / steps;
  // The two halves: the 192 features, and the network on them.
  const auto t1 = Clock::now();
  std::vector<float> f;
  for (int s = 0; s < steps; ++s) {
    in.matched_reference = s % a;
    f = learned.features(in);
  }
  const double features_us = std::chrono::duration<double, std::micro>(Clock::now() - t1).count() / steps;
  const auto t2 = Clock::now();
  for (int s = 0; s < steps; ++s) sink += learned.probabilityOfFeatures(f);
  const double network_us = std::chrono::duration<double, std::micro>(Clock::now() - t2).count() / steps;
  std::cout << "score " << a << " refs, " << b << "-d: " << us << " us/step (features " << features_us
            << ", standardise + network " << network_us << "; checksum " << sink << ")\n";
  std::filesystem::remove(model);
  return 0;
} catch (const std::exception& e) {
  std::cerr << "advpr_bench_integrity_mlp: " << e.what() << "\n";
  return 1;
}
