// The live pipeline's latency (issue 25): per-frame wall time of
// LivePipeline::step (describe -> match -> place matcher -> detector ->
// navigator) on decoded Gardens Point frames, p50 / p99 and frames per
// second, for every descriptor of bench/live-latency.yaml with its sequence
// matcher and real detector; and what a detector written in Python costs per
// step over its C++ twin: the two methods (ratio_cpp, ratio_python) on the
// batch path (no describing), alternating rounds, the median difference.
//   advpr_bench_live bench/live-latency.yaml FRAMES_DIR [rounds]
#include <advpr/image_io.hpp>

#include "live/live.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>

namespace fs = std::filesystem;

namespace {

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double at = p * static_cast<double>(v.size() - 1);
  const auto k = static_cast<std::size_t>(at);
  return k + 1 < v.size() ? v[k] + (at - static_cast<double>(k)) * (v[k + 1] - v[k]) : v[k];
}

double median(std::vector<double> v) { return percentile(std::move(v), 0.5); }

advpr::LivePipeline make(const fs::path& manifest, advpr::Registry& registry, const std::string& descriptor,
                         const std::string& method) {
  advpr::LiveOptions o;
  o.descriptor = descriptor;
  o.method = method;
  return advpr::LivePipeline(manifest, registry, o);
}

// Seconds per step of the batch path over every frame.
double batchSecondsPerStep(advpr::LivePipeline& p) {
  p.reset();
  const auto start = std::chrono::steady_clock::now();
  for (int f = 0; f < p.batchQueryCount(); ++f) p.stepBatchFrame(f, f == 0 ? 0.0 : 1.0);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / p.batchQueryCount();
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 3) {
    std::cerr << "usage: advpr_bench_live MANIFEST FRAMES_DIR [rounds]\n";
    return 2;
  }
  const fs::path manifest = argv[1];
  const int rounds = argc > 3 ? std::stoi(argv[3]) : 5;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(argv[2]))
    if (e.path().extension() == ".jpg" || e.path().extension() == ".png") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<cv::Mat> frames;
  for (const auto& f : files) frames.push_back(advpr::readImage(f));
  advpr::Registry registry;

  std::cout << "| descriptor | method | p50 ms | p99 ms | mean ms | frames/s |\n|---|---|---:|---:|---:|---:|\n";
  for (const char* descriptor : {"thumbnail-64x32", "hog-64x32", "squeezenet-gem", "mobilenetv2-gem"}) {
    auto p = make(manifest, registry, descriptor, "seq_feature_pca");
    for (int w = 0; w < 5; ++w) p.step(frames[static_cast<std::size_t>(w)], 1.0);  // warm caches and lazy set-up
    p.reset();
    std::vector<double> latency;
    for (int r = 0; r < rounds; ++r) {
      for (std::size_t f = 0; f < frames.size(); ++f) latency.push_back(p.step(frames[f], f == 0 ? 0.0 : 1.0).latency_ms);
      p.reset();
    }
    double mean = 0;
    for (double l : latency) mean += l;
    mean /= static_cast<double>(latency.size());
    std::cout << fmt::format("| {} | seqslam + feature_statistics | {:.2f} | {:.2f} | {:.2f} | {:.1f} |\n", descriptor,
                             percentile(latency, 0.5), percentile(latency, 0.99), mean, 1000.0 / mean)
              << std::flush;
  }

  auto cpp = make(manifest, registry, "hog-64x32", "ratio_cpp");
  auto python = make(manifest, registry, "hog-64x32", "ratio_python");
  batchSecondsPerStep(cpp);
  batchSecondsPerStep(python);
  std::vector<double> cpp_us, python_us, overhead_us;
  for (int r = 0; r < std::max(rounds, 5) * 4; ++r) {  // alternating: both see the same machine state
    const double c = batchSecondsPerStep(cpp) * 1e6, py = batchSecondsPerStep(python) * 1e6;
    cpp_us.push_back(c);
    python_us.push_back(py);
    overhead_us.push_back(py - c);
  }
  std::cout << fmt::format("\nper step, batch path, hog-64x32: match_ratio (C++) {:.2f} us, py_match_ratio (Python) {:.2f} us; "
                           "Python's overhead {:.2f} us median over {} alternating rounds (min {:.2f}, max {:.2f})\n",
                           median(cpp_us), median(python_us), median(overhead_us), overhead_us.size(),
                           *std::min_element(overhead_us.begin(), overhead_us.end()),
                           *std::max_element(overhead_us.begin(), overhead_us.end()));
  return 0;
} catch (const std::exception& e) {
  std::cerr << "advpr_bench_live: " << e.what() << "\n";
  return 1;
}
