// Detector metrics as pure functions (VPR_Tutorial style: checked inputs, no
// state). Scores: larger = more likely attacked; `clean` holds the scores of
// negatives, `attacked` of positives. A detector flags a score > threshold.
#pragma once
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

namespace advpr::metrics {

struct RocPoint {
  double threshold, fpr, tpr;
};
// Every distinct operating point, from "flag nothing" (0, 0) to "flag all" (1, 1).
std::vector<RocPoint> rocCurve(const std::vector<double>& clean, const std::vector<double>& attacked);
// Both classes' scores as counts over their distinct values: all that AUC
// and average precision read, and all a bootstrap resample changes (it
// draws indices; the values' order is sorted once, not per resample).
struct RankedScores {
  std::vector<double> values;           // the distinct scores of both classes, ascending
  std::vector<double> clean, attacked;  // how many scores of each class equal values[k]
  double clean_total = 0, attacked_total = 0;
};
RankedScores rankScores(const std::vector<double>& clean, const std::vector<double>& attacked);
// Area under the ROC curve = P(attacked score > clean score) + 0.5 P(tie).
double auc(const std::vector<double>& clean, const std::vector<double>& attacked);
double aucOf(const RankedScores& scores);
// Area under the precision-recall curve as average precision: the precision
// at each distinct threshold weighted by the recall it adds.
double averagePrecision(const std::vector<double>& clean, const std::vector<double>& attacked);
double averagePrecisionOf(const RankedScores& scores);
// Percentile bootstrap 95% interval of any statistic of the two score sets,
// resampling each class separately: O(n) per resample after one sort.
using ScoreStatistic = std::function<double(const RankedScores&)>;
std::pair<double, double> bootstrapInterval(const std::vector<double>& clean, const std::vector<double>& attacked,
                                            const ScoreStatistic& statistic, int resamples, std::uint64_t seed);
// Several statistics' intervals from the same resamples (one set of draws;
// each equals its bootstrapInterval with this seed).
std::vector<std::pair<double, double>> bootstrapIntervals(const std::vector<double>& clean,
                                                         const std::vector<double>& attacked,
                                                         const std::vector<ScoreStatistic>& statistics, int resamples,
                                                         std::uint64_t seed);
// The interval of average precision (bootstrapInterval of it).
std::pair<double, double> averagePrecisionInterval(const std::vector<double>& clean,
                                                   const std::vector<double>& attacked, int resamples,
                                                   std::uint64_t seed);
// Wilson score 95% interval of a proportion `successes` / `n` (n > 0).
std::pair<double, double> proportionInterval(double successes, double n);
// Percentile bootstrap 95% interval of the AUC, resampling each class separately.
std::pair<double, double> aucInterval(const std::vector<double>& clean, const std::vector<double>& attacked,
                                      int resamples, std::uint64_t seed);
// The lowest threshold at which at most `fpr` of `clean` scores are flagged.
double thresholdForFpr(const std::vector<double>& clean, double fpr);
// Share of `scores` above `threshold`.
double shareAbove(const std::vector<double>& scores, double threshold);

}  // namespace advpr::metrics
