// Deterministic random inputs shared by the tests and benchmarks.
#pragma once
#include <advpr/features.hpp>
#include <advpr/rng.hpp>

#include <opencv2/core.hpp>

namespace test_support {

// rows x cols values uniform in [-1, 1).
inline advpr::FeatureMatrix randomMatrix(int rows, int cols, std::uint64_t seed) {
  advpr::Rng rng(seed);
  advpr::FeatureMatrix m(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m(r, c) = static_cast<float>(rng.uniform(-1, 1));
  return m;
}

// An 8-bit BGR image of uniform random pixels.
inline cv::Mat randomImage(int rows, int cols, std::uint64_t seed) {
  advpr::Rng rng(seed);
  cv::Mat m(rows, cols, CV_8UC3);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols * 3; ++c) m.ptr(r)[c] = static_cast<uchar>(rng.below(256));
  return m;
}

}  // namespace test_support
