// Metrics of the paper (IV-D) as pure functions with checked shapes
// (VPR_Tutorial style). Inputs are per-step (or per-trial) vectors.
#pragma once
#include <vector>

namespace advpr::metrics {

// |estimated - true| per step; sizes must match.
std::vector<double> alongTrackErrors(const std::vector<double>& estimated,
                                     const std::vector<double>& truth);
double mean(const std::vector<double>& values);
double median(std::vector<double> values);
double max(const std::vector<double>& values);
// Share (0..1) of true flags.
double share(const std::vector<bool>& flags);
// Longest run of consecutive true flags.
int longestRun(const std::vector<bool>& flags);
// Share of errors within tolerance (Recall@1 when errors are of the top match).
double recallAt(const std::vector<double>& errors, double tolerance);
// Loss-of-Vehicle: more than `threshold` (share, 0..1) of the traverse attacked.
bool lossOfVehicle(double attacked_share, double threshold);
// Share of traverses completed (no LoV) for each threshold.
std::vector<double> completedShare(const std::vector<double>& attacked_shares,
                                   const std::vector<double>& thresholds);

}  // namespace advpr::metrics
