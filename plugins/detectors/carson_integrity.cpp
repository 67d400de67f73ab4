// Carson, Ford & Milford's integrity monitor ("Predicting to improve:
// integrity measures for assessing visual localization performance",
// RA-L 2022), as the authors' lab publishes it (QVPR/pyaarapsi): "factors"
// of the distance row D from the query to every reference, standardised,
// into an RBF SVM with Platt probabilities, trained to flag a match outside
// the tolerance -- an integrity monitor judges the localisation, whatever
// made it wrong (LearnedDetector::TrainingTarget::WrongMatch). The paper's
// two factors are the default; the lab's others are options. Each factor of
// a row of N distances (m: the first index of the smallest; r = max - min):
//   va    (m1 - m0) / r over the two smallest local minima m0 <= m1 (an
//         interior point no larger than either neighbour; an end smaller
//         than its one neighbour, or a low as below); fewer than two
//         minima: 1; r = 0 (a constant row): 0
//   grad  D[m-1] + D[m+1] - 2 D[m]; at an end, its one neighbour minus D[m]
//   area  sum over i in [m - w, m + w) of (max - D[i]), over the sum over
//         all i, with w = round(min(N / 100, 10)) (halves to even); 0 when
//         every distance is the maximum
//   dlows share of "lows": points no larger than either neighbour, the
//         neighbour past an end taken as 0 (an end is a low only at D = 0)
//   mlows mean of D^2 over the lows (0 with none)
//   smean mean(D) / r;  sstd  sd(D) / r (population); both 0 when r = 0
//   lgrad slope through the origin of min-max normalised D against the
//         along-route distance to the match, over references nearer than
//         `cutoff`;  lcoef  the squared Pearson correlation of those pairs
//         (0 with fewer than two pairs or no spread)
// `normalise` min-max normalises D first (the lab's `norm` option).
// `accept_after` > 1 is Claxton et al.'s history-based verification ("Improving
// visual place recognition based robot navigation by verifying localization
// estimates", RA-L 2024): an estimate is accepted only once the monitor has
// accepted that many in a row.
#include <advpr/error.hpp>
#include <advpr/learned_detector.hpp>

#include "history_verification.hpp"
#include "name_list.hpp"

#include <algorithm>
#include <cfenv>
#include <cmath>
#include <numeric>

namespace advpr {
namespace {

const std::vector<std::string> kFactors{"va", "grad", "area", "dlows", "mlows", "smean", "sstd", "lgrad", "lcoef"};

std::vector<std::string> parseFactors(const std::string& text) {
  return parseNameList(text, kFactors, "factors", fmt::format("{}", fmt::join(kFactors, ", ")));
}

double vaFactor(const std::vector<double>& d, double range) {
  if (range <= 0) return 0.0;
  const std::size_t n = d.size();
  std::vector<double> minima;
  for (std::size_t i = 0; i < n; ++i) {
    // An end: smaller than its one neighbour, or a low (no larger, with the neighbour past it taken as 0).
    const bool is_min = i == 0       ? d[0] < d[1] || (d[0] <= 0 && d[0] <= d[1])
                        : i + 1 == n ? d[i] < d[i - 1] || (d[i] <= 0 && d[i] <= d[i - 1])
                                     : d[i] <= d[i - 1] && d[i] <= d[i + 1];
    if (is_min) minima.push_back(d[i]);
  }
  if (minima.size() < 2) return 1.0;
  std::partial_sort(minima.begin(), minima.begin() + 2, minima.end());
  return (minima[1] - minima[0]) / range;
}

double gradFactor(const std::vector<double>& d, std::size_t m) {
  const std::size_t n = d.size();
  if (n < 2) return 0.0;
  if (m == 0) return d[1] - d[0];
  if (m + 1 == n) return d[n - 2] - d[n - 1];
  return (d[m - 1] - d[m]) + (d[m + 1] - d[m]);
}

double areaFactor(const std::vector<double>& d, std::size_t m, double max) {
  const auto n = static_cast<long>(d.size());
  std::fesetround(FE_TONEAREST);
  const long w = std::lrint(std::min(static_cast<double>(n) * 0.01, 10.0));  // halves to even, as numpy rounds
  double inside = 0, all = 0;
  for (long i = 0; i < n; ++i) {
    all += max - d[static_cast<std::size_t>(i)];
    if (i >= static_cast<long>(m) - w && i < static_cast<long>(m) + w) inside += max - d[static_cast<std::size_t>(i)];
  }
  return all > 0 ? inside / all : 0.0;
}

// dlows and mlows.
std::pair<double, double> lowFactors(const std::vector<double>& d) {
  const std::size_t n = d.size();
  double count = 0, squares = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double left = i == 0 ? 0.0 : d[i - 1], right = i + 1 == n ? 0.0 : d[i + 1];
    if (d[i] <= left && d[i] <= right) {
      ++count;
      squares += d[i] * d[i];
    }
  }
  return {count / static_cast<double>(n), count > 0 ? squares / count : 0.0};
}

// lgrad and lcoef.
std::pair<double, double> linearFactors(const std::vector<double>& d, std::size_t m, double min, double range,
                                        const std::vector<double>& places, double cutoff) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double apart = std::abs(places[i] - places[m]);
    if (apart < cutoff) {
      x.push_back(apart);
      y.push_back(range > 0 ? (d[i] - min) / range : 0.0);
    }
  }
  if (x.size() < 2) return {0.0, 0.0};
  double xx = 0, xy = 0, mx = 0, my = 0;
  for (std::size_t k = 0; k < x.size(); ++k) xx += x[k] * x[k], xy += x[k] * y[k], mx += x[k], my += y[k];
  mx /= static_cast<double>(x.size());
  my /= static_cast<double>(x.size());
  double sxx = 0, syy = 0, sxy = 0;
  for (std::size_t k = 0; k < x.size(); ++k)
    sxx += (x[k] - mx) * (x[k] - mx), syy += (y[k] - my) * (y[k] - my), sxy += (x[k] - mx) * (y[k] - my);
  const double slope = xx > 0 ? xy / xx : 0.0;
  return {slope, sxx > 0 && syy > 0 ? sxy * sxy / (sxx * syy) : 0.0};
}

class CarsonIntegrity : public ClonableDetector<CarsonIntegrity, LearnedDetector> {
 public:
  explicit CarsonIntegrity(const Params& p)
      : ClonableDetector(p), factors_(parseFactors(p.getString("factors"))), normalise_(p.getBool("normalise")),
        cutoff_(p.getDouble("cutoff")), history_(p.get<int>("accept_after")) {}

  TrainingTarget trainingTarget() const override { return TrainingTarget::WrongMatch; }
  void reset() override { history_.reset(); }
  DetectionReport detect(const DetectionInput& input, Rng& rng) override {
    DetectionReport report = LearnedDetector::detect(input, rng);
    report.attacked = history_.flag(report.attacked);
    return report;
  }
  std::vector<std::string> featureNames() const override { return factors_; }
  void fitFeatures(const DetectorSetup& setup) override {
    if (setup.reference_position) places_ = *setup.reference_position;
  }

  std::vector<float> features(const DetectionInput& in) const override {
    if (!in.distances || in.reference_count < 1) fail("carson_integrity needs the distance row (needsDistances)");
    std::vector<double> d(in.distances, in.distances + in.reference_count);
    auto [lo, hi] = std::minmax_element(d.begin(), d.end());
    double min = *lo, max = *hi;
    if (normalise_) {
      for (double& v : d) v = max > min ? (v - min) / (max - min) : 0.0;
      min = 0.0, max = max > min ? 1.0 : 0.0;
    }
    const double range = max - min;
    const auto m = static_cast<std::size_t>(std::min_element(d.begin(), d.end()) - d.begin());
    const double mean = std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
    double var = 0;
    for (double v : d) var += (v - mean) * (v - mean);
    const double sd = std::sqrt(var / static_cast<double>(d.size()));
    const auto lows = lowFactors(d);
    std::pair<double, double> linear{0.0, 0.0};
    if (std::find(factors_.begin(), factors_.end(), "lgrad") != factors_.end() ||
        std::find(factors_.begin(), factors_.end(), "lcoef") != factors_.end()) {
      if (places_.size() != d.size()) fail("carson_integrity: lgrad/lcoef need the map's places (fit first)");
      linear = linearFactors(d, m, min, range, places_, cutoff_);
    }
    std::vector<float> out;
    for (const auto& f : factors_) {
      double v = 0;
      if (f == "va") v = vaFactor(d, range);
      else if (f == "grad") v = gradFactor(d, m);
      else if (f == "area") v = areaFactor(d, m, max);
      else if (f == "dlows") v = lows.first;
      else if (f == "mlows") v = lows.second;
      else if (f == "smean") v = range > 0 ? mean / range : 0.0;
      else if (f == "sstd") v = range > 0 ? sd / range : 0.0;
      else if (f == "lgrad") v = linear.first;
      else if (f == "lcoef") v = linear.second;
      out.push_back(static_cast<float>(v));
    }
    return out;
  }

 private:
  std::vector<std::string> factors_;
  bool normalise_;
  double cutoff_;
  AcceptanceRun history_;
  std::vector<double> places_;
};

std::vector<ParamSpec> specs() {
  auto s = learnedDetectorParams();
  for (auto& spec : s)
    if (spec.name == "classifier") spec.default_value = std::string("svm_rbf");  // the paper's classifier
  s.push_back(stringParam("factors", "va,grad", {}, "comma-separated: va, grad (the paper's), area, dlows, mlows, "
                                                    "smean, sstd, lgrad, lcoef"));
  s.push_back(boolParam("normalise", false, "min-max normalise the distance row before the factors"));
  s.push_back(doubleParam("cutoff", 2.0, 1e-9, 1e12, "lgrad/lcoef: references nearer the match than this (route units)"));
  s.push_back(acceptAfterParam());
  return s;
}

}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::CarsonIntegrity>("carson_integrity",
      "Carson et al. 2022 integrity monitor: distance-row factors (VA ratio, gradient, ...) -> RBF SVM, flags wrong matches",
      advpr::specs());
}
