// A learned VPR integrity monitor: statistics of the row of distances from
// the query to every reference, fed to a classifier (OpenCV ml) trained on
// clean and attacked calibration queries. The features follow the VPR
// integrity literature: Carson, Ford & Milford, "Predicting to improve:
// integrity measures for assessing visual localization performance" (RA-L
// 2022) and "... (IROS 2023)" use the best and k-th match distances, their
// ratios and the distance vector's spread; QUT's integrity work adds the
// shape of the minimum along the route (a true match has a sharp, spatially
// coherent valley, an attacked query a flat or split one).
#include <advpr/error.hpp>
#include <advpr/learned_detector.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace advpr {
namespace {
class IntegrityMonitor : public ClonableDetector<IntegrityMonitor, LearnedDetector> {
 public:
  explicit IntegrityMonitor(const Params& p)
      : ClonableDetector(p), window_(p.get<int>("window")) {}

  std::vector<std::string> featureNames() const override {
    return {"best",         "ratio_best_second", "ratio_best_5th", "ratio_best_10th", "row_mean",
            "row_spread",   "best_z",            "valley_depth",   "valley_width",    "softmax_entropy",
            "second_apart", "top10_apart"};
  }

  std::vector<float> features(const DetectionInput& in) const override {
    if (!in.distances || in.reference_count < 2)
      fail("integrity_monitor needs the distance row to every reference (got {} references)", in.reference_count);
    const int n = in.reference_count;
    std::vector<float> sorted(in.distances, in.distances + n);
    const int k = std::min(n, 10);
    std::partial_sort(sorted.begin(), sorted.begin() + k, sorted.end());
    const double best = sorted[0], eps = 1e-9;
    auto kth = [&](int i) { return static_cast<double>(sorted[std::min(i, k) - 1]); };
    double mean = 0, sq = 0;
    for (int r = 0; r < n; ++r) mean += in.distances[r];
    mean /= n;
    for (int r = 0; r < n; ++r) sq += (in.distances[r] - mean) * (in.distances[r] - mean);
    const double spread = std::sqrt(sq / n) + eps;
    // The valley around the match: how much higher the neighbours `window` away are.
    const int m = in.matched_reference;
    double side = 0;
    int sides = 0;
    for (int off : {-window_, window_})
      if (m + off >= 0 && m + off < n) side += in.distances[m + off], ++sides;
    const double valley_depth = sides ? (side / sides - best) / spread : 0.0;
    int width = 0;  // references next to the match within 10% of the spread of the best
    for (int r = m - 1; r >= 0 && in.distances[r] - best < 0.1 * spread; --r) ++width;
    for (int r = m + 1; r < n && in.distances[r] - best < 0.1 * spread; ++r) ++width;
    // Softmax over negative standardised distances: a confident match has low entropy.
    double z = 0, h = 0;
    for (int r = 0; r < n; ++r) z += std::exp(-(in.distances[r] - best) / spread);
    for (int r = 0; r < n; ++r) {
      const double p = std::exp(-(in.distances[r] - best) / spread) / z;
      if (p > 0) h -= p * std::log(p);
    }
    // How far along the route the runner-ups lie from the match.
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + k, order.end(),
                      [&](int a, int b) { return in.distances[a] < in.distances[b]; });
    const int second = order[k > 1 ? 1 : 0];
    double apart = 0;
    for (int j = 1; j < k; ++j) apart += std::abs(order[j] - order[0]);
    return {static_cast<float>(best / (mean + eps)),
            static_cast<float>(best / (kth(2) + eps)),
            static_cast<float>(best / (kth(5) + eps)),
            static_cast<float>(best / (kth(10) + eps)),
            static_cast<float>(mean),
            static_cast<float>(spread / (mean + eps)),
            static_cast<float>((mean - best) / spread),
            static_cast<float>(valley_depth),
            static_cast<float>(std::log1p(width)),
            static_cast<float>(h / std::log(static_cast<double>(n))),
            static_cast<float>(std::log1p(std::abs(second - order[0]))),
            static_cast<float>(std::log1p(k > 1 ? apart / (k - 1) : 0.0))};
  }

 private:
  int window_;
};

std::vector<ParamSpec> specs() {
  auto s = learnedDetectorParams();
  s.push_back(intParam("window", 5, 1, 100000, "references either side of the match for the valley depth"));
  return s;
}
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::IntegrityMonitor>("integrity_monitor",
      "learned VPR integrity monitor: distance-row statistics -> OpenCV ml classifier (advpr train-detector)",
      advpr::specs());
}
