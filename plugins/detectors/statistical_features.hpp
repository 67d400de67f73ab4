// The 48 statistical features Claxton et al. ("Improving visual place
// recognition based robot navigation by verifying localization estimates",
// RA-L 2024) compute from each of four vectors -- the distance row, the
// query descriptor, the matched reference descriptor and their difference --
// as the authors publish them (QVPR/aarapsiproject, Statistical_Features.md).
// Pure functions of one vector; each definition, with the rules where the
// published text leaves a choice, is in docs/detectors.md ("Claxton et al.
// 2024's statistical features").
#pragma once
#include <array>
#include <string>
#include <vector>

namespace advpr::claxton {

inline constexpr int kFeatureCount = 48;

// The features of x[0..n) in the published order (index 1 first). Any value
// that divides by zero or is otherwise not finite is 0, as published.
std::array<double, kFeatureCount> statisticalFeatures(const float* x, int n);

// Short names in the same order ("norm_mean", "p00", ..., "min_gradient").
const std::vector<std::string>& featureNames();

// x[0..n) sorted ascending (a radix sort from 256 values up).
std::vector<float> sortedValues(const float* x, int n);

}  // namespace advpr::claxton
