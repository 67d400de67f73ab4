// SeqSLAM-style sequence matching (Milford & Wyeth 2012), online: each
// distance row is contrast-enhanced over a window of neighbouring references,
// and the place is the end of the best straight trajectory through the last
// L enhanced rows, searched over a range of velocities. The trajectory's
// offsets come from the odometer (frames driven as measured, so the velocity
// range also absorbs its scale error), not from frame counts: the robot
// changes speed.
#include "route.hpp"

#include <deque>

namespace advpr {
namespace {
class SeqSlamMatcher : public ClonableMatcher<SeqSlamMatcher> {
 public:
  explicit SeqSlamMatcher(const Params& p)
      : length_(p.get<int>("length")), window_(p.get<int>("window")), v_min_(p.getDouble("v_min")),
        v_max_(p.getDouble("v_max")), v_steps_(p.get<int>("v_steps")), exclusion_(p.get<int>("exclusion")) {
    if (v_max_ < v_min_) fail("seqslam: v_max ({}) must not be below v_min ({})", v_max_, v_min_);
  }
  void fit(const MatcherSetup& setup) override { route_ = ReferenceRoute::of(setup, "seqslam"); }
  void reset() override { history_.clear(); }

  PlaceEstimate observe(const MatcherObservation& o) override {
    const int n = o.reference_count;
    if (n != route_.size) fail("seqslam: fitted on {} references, observed a row of {}", route_.size, n);
    Seen seen{enhance(o.distances, n), std::vector<float>(o.distances, o.distances + n), o.odometer};
    history_.push_front(std::move(seen));
    if (static_cast<int>(history_.size()) > length_) history_.pop_back();

    // Best trajectory ending at each reference (over all velocities): its
    // mean enhanced difference, and the mean raw distance along it.
    std::vector<float> best_enhanced(n, std::numeric_limits<float>::infinity()), best_raw(n, 0.f);
    const int k_count = static_cast<int>(history_.size());
    std::vector<double> offset(k_count);
    for (int k = 0; k < k_count; ++k)
      offset[k] = (history_[0].odometer - history_[k].odometer) * route_.frames_per_unit;
    // Per velocity, the trajectory sums are shifted rows added up: each row
    // k adds into the ends j whose point r = j - shift_k lies on the route.
    std::vector<double> enhanced(n), raw(n);
    std::vector<int> terms(n);
    for (int s = 0; s < v_steps_; ++s) {
      const double v = v_steps_ == 1 ? v_min_ : v_min_ + (v_max_ - v_min_) * s / (v_steps_ - 1);
      std::fill(enhanced.begin(), enhanced.end(), 0.0);
      std::fill(raw.begin(), raw.end(), 0.0);
      std::fill(terms.begin(), terms.end(), 0);
      for (int k = 0; k < k_count; ++k) {
        const int shift = static_cast<int>(std::lround(v * offset[k]));
        const float* e = history_[k].enhanced.data();
        const float* d = history_[k].raw.data();
        for (int j = std::max(0, shift), end = std::min(n, n + shift); j < end; ++j) {
          enhanced[j] += e[j - shift];
          raw[j] += d[j - shift];
          ++terms[j];
        }
      }
      for (int j = 0; j < n; ++j) {
        if (terms[j] == 0) continue;  // k = 0 (shift 0) reaches every j; kept for clarity
        const float score = static_cast<float>(enhanced[j] / terms[j]);
        if (score < best_enhanced[j]) {
          best_enhanced[j] = score;
          best_raw[j] = static_cast<float>(raw[j] / terms[j]);
        }
      }
    }
    const int place = static_cast<int>(std::min_element(best_enhanced.begin(), best_enhanced.end()) - best_enhanced.begin());
    // The runner-up trajectory's raw distance, away from the winner.
    int runner = -1;
    for (int j = 0; j < n; ++j)
      if (std::abs(j - place) > exclusion_ && (runner < 0 || best_enhanced[j] < best_enhanced[runner])) runner = j;
    return {place, best_raw[place], runner < 0 ? best_raw[place] : best_raw[runner]};
  }

 private:
  struct Seen {
    std::vector<float> enhanced, raw;
    double odometer;
  };
  // Local contrast enhancement: each distance standardised by the mean and
  // standard deviation of the row over `window` references around it.
  std::vector<float> enhance(const float* row, int n) const {
    std::vector<double> sum(n + 1, 0.0), sq(n + 1, 0.0);
    for (int j = 0; j < n; ++j) {
      sum[j + 1] = sum[j] + row[j];
      sq[j + 1] = sq[j] + static_cast<double>(row[j]) * row[j];
    }
    std::vector<float> out(n);
    const int half = window_ / 2;
    for (int j = 0; j < n; ++j) {
      const int a = std::max(0, j - half), b = std::min(n, j + half + 1);
      const double count = b - a, mean = (sum[b] - sum[a]) / count;
      const double var = std::max(0.0, (sq[b] - sq[a]) / count - mean * mean);
      out[j] = static_cast<float>((row[j] - mean) / std::max(std::sqrt(var), 1e-6));
    }
    return out;
  }

  int length_, window_;
  double v_min_, v_max_;
  int v_steps_, exclusion_;
  ReferenceRoute route_;
  std::deque<Seen> history_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::SeqSlamMatcher>("seqslam",
      "SeqSLAM sequence matching: contrast-enhanced rows, best trajectory over the last L queries (Milford & Wyeth 2012)",
      {advpr::intParam("length", 10, 1, 1000, "queries in the sequence (L)"),
       advpr::intParam("window", 10, 2, 10000, "references in the contrast-enhancement window"),
       advpr::doubleParam("v_min", 0.8, 0.0, 10.0, "slowest trajectory, reference frames per frame driven (odometer)"),
       advpr::doubleParam("v_max", 1.2, 0.0, 10.0, "fastest trajectory"),
       advpr::intParam("v_steps", 5, 1, 100, "velocities tried between v_min and v_max"),
       advpr::intParam("exclusion", 5, 0, 100000, "references around the best left out of the runner-up")});
}
