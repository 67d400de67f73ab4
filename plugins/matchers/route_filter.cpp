// Route-constrained Bayes filter (a discrete HMM along the reference route):
// the belief over reference frames moves on by the odometer's reading
// (Gaussian spread growing with the distance, plus a small probability of
// being anywhere: a wrong fix or a kidnap), then is weighted by how well each
// reference matches the query as seen. The estimate is the belief's mode.
#include "route.hpp"

namespace advpr {
namespace {
class RouteFilter : public ClonableMatcher<RouteFilter> {
 public:
  explicit RouteFilter(const Params& p)
      : motion_noise_(p.getDouble("motion_noise")), min_spread_(p.getDouble("min_spread")),
        anywhere_(p.getDouble("anywhere")), sharpness_(p.getDouble("sharpness")), exclusion_(p.get<int>("exclusion")) {}
  void fit(const MatcherSetup& setup) override { route_ = ReferenceRoute::of(setup, "route_filter"); }
  void reset() override {
    belief_.clear();
    last_odometer_ = 0;
  }

  PlaceEstimate observe(const MatcherObservation& o) override {
    const int n = o.reference_count;
    if (n != route_.size) fail("route_filter: fitted on {} references, observed a row of {}", route_.size, n);
    // Successive views of one stretch of route are not independent: a robot
    // that drives half as far between them learns about as much from two as
    // from one. The likelihood's weight is the frames driven since the last
    // view (1 for the first), kept within [0.5, 4].
    double weight = 1.0;
    if (belief_.empty()) {
      belief_.assign(n, 1.0 / n);  // the start is unknown
    } else {
      const double shift = (o.odometer - last_odometer_) * route_.frames_per_unit;
      predict(shift);
      weight = std::clamp(std::abs(shift), 0.5, 4.0);
    }
    last_odometer_ = o.odometer;
    // Likelihood exp(-weight * sharpness * (d - d_min) / spread of the row): scale-free,
    // so one setting serves Euclidean and cosine distances of any descriptor.
    const float* d = o.distances;
    double lo = d[0], mean = 0;
    for (int j = 0; j < n; ++j) lo = std::min<double>(lo, d[j]), mean += d[j];
    mean /= n;
    const double spread = std::max(mean - lo, 1e-12);
    double total = 0;
    const double rate = weight * sharpness_ / spread;
    for (int j = 0; j < n; ++j) total += (belief_[j] *= std::exp(-rate * (d[j] - lo)));
    for (auto& b : belief_) b /= total;
    const int place = static_cast<int>(std::max_element(belief_.begin(), belief_.end()) - belief_.begin());
    std::vector<float> distances(d, d + n);
    return {place, d[place], bestOutside(distances, place, exclusion_)};
  }

 private:
  // b'(j) = (1 - anywhere) * sum_i b(i) N(j - i; shift, sigma) + anywhere / n
  void predict(double shift) {
    const int n = static_cast<int>(belief_.size());
    const double sigma = std::max(min_spread_, motion_noise_ * std::abs(shift));
    const int reach = static_cast<int>(std::ceil(3 * sigma));
    const int centre = static_cast<int>(std::lround(shift));
    const double frac = shift - centre;
    std::vector<double> kernel(2 * reach + 1);
    double norm = 0;
    for (int t = -reach; t <= reach; ++t) norm += (kernel[t + reach] = std::exp(-0.5 * std::pow((t - frac) / sigma, 2)));
    std::vector<double> moved(n, 0.0);
    for (int i = 0; i < n; ++i) {
      if (belief_[i] < 1e-300) continue;
      for (int t = -reach; t <= reach; ++t) {
        const int j = i + centre + t;
        if (j >= 0 && j < n) moved[j] += belief_[i] * kernel[t + reach] / norm;
      }
    }
    double total = 0;
    for (double m : moved) total += m;
    for (int j = 0; j < n; ++j) belief_[j] = (1 - anywhere_) * (total > 0 ? moved[j] / total : 1.0 / n) + anywhere_ / n;
  }

  double motion_noise_, min_spread_, anywhere_, sharpness_;
  int exclusion_;
  ReferenceRoute route_;
  std::vector<double> belief_;
  double last_odometer_ = 0;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::RouteFilter>("route_filter",
      "discrete Bayes (HMM) filter along the reference route, moved by odometry, weighted by the distance row",
      {advpr::doubleParam("motion_noise", 0.2, 0.0, 10.0, "spread of a move, as a share of the frames driven"),
       advpr::doubleParam("min_spread", 1.0, 0.1, 1000.0, "smallest spread of a move, in reference frames"),
       advpr::doubleParam("anywhere", 0.001, 0.0, 1.0, "probability of being anywhere after a move (recovers from a wrong fix)"),
       advpr::doubleParam("sharpness", 0.5, 0.01, 1000.0,
                          "likelihood exp(-sharpness w (d - d_min) / (mean d - d_min)), w = reference frames driven since the last view"),
       advpr::intParam("exclusion", 5, 0, 100000, "references around the best left out of the runner-up")});
}
