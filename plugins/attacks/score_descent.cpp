// The white-box statistics-preserving attack (issue 39): score_search's aim
// -- a wrong fix, the match at least `min_offset` from the robot's pose +
// odometry, that the detector finds clean-looking -- reached by gradient
// descent on the detector's own score. A white box holds the detector
// (its code, parameters and model file): the kernel hands it a replica of
// the robot's front end and detector (AdaptiveAttackContext::replica),
// which it may run offline as often as it likes. The score's gradient is
// taken by central differences through that replica, so it is exact where
// the detector is differentiable (a logistic monitor on distance-row
// statistics) and the slope of its steps where it is not.
// It starts from a reference-based push: the `fraction` share of
// dimensions where the nearest wrong place's reference differs most from
// the query, copied. Each step differentiates the score on `coordinates` of
// those dimensions drawn at random (block coordinate descent) and moves
// them `step` (descriptor units) against it, kept only if the match stays
// wrong and the score falls (else the step halves), until the replica lets
// it through. It sends the result if the replica does not flag it, else the
// query clean; against a method
// without a detector, the push alone.
#include "place_push.hpp"

#include <advpr/error.hpp>

#include <algorithm>
#include <cmath>

namespace advpr {
namespace {

class ScoreDescent : public Attack {
 public:
  explicit ScoreDescent(const Params& p)
      : min_offset_(p.getDouble("min_offset")), step_(p.getDouble("step")), delta_(p.getDouble("delta")),
        steps_(p.get<int>("steps")), coordinates_(p.get<int>("coordinates")) {}
  AttackSpace space() const override { return AttackSpace::Feature; }
  bool detectorAware() const override { return true; }

  std::vector<int> attackAdaptive(Eigen::Ref<FeatureRow> q, const FeatureAttackContext& ctx,
                                  const AdaptiveAttackContext& a, Rng& rng) const override {
    if (!a.replica && a.threat != ThreatModel::WhiteBox)
      fail("score_descent descends the detector's own score through its replica: declare threat_model: white_box");
    const FeatureRow clean = q;
    const double anchor = place_push::anchorOf(clean, ctx, a);
    const int source = nearestWrongPlace(clean, ctx, *a.reference_position, anchor);
    if (source < 0) return holdBack(q, clean);
    const auto dims = place_push::pushToward(q, clean, ctx, source, ctx.fraction);
    if (!a.replica) return dims;  // a method without a detector: nothing to evade, the push alone
    ProbeOutcome best = a.replica->probe(FeatureRow(q));
    if (!harmful(best, anchor)) return holdBack(q, clean);
    FeatureRow trial = q;
    double step = step_;
    // Until the replica lets it through: past that, lower scores buy nothing a deterministic detector checks.
    for (int s = 0; s < steps_ && step > 1e-6 && best.flagged; ++s) {
      const auto picked = pick(dims, rng);
      std::vector<double> slope(picked.size());
      double norm = 0;
      for (std::size_t j = 0; j < picked.size(); ++j) {
        slope[j] = partial(q, picked[j], ctx, *a.replica);
        norm += slope[j] * slope[j];
      }
      if (norm == 0) break;  // flat here: nothing to descend
      trial = q;
      for (std::size_t j = 0; j < picked.size(); ++j)
        trial[picked[j]] = clamped(q[picked[j]] - static_cast<float>(step * slope[j] / std::sqrt(norm)), ctx);
      const ProbeOutcome out = a.replica->probe(trial);
      if (harmful(out, anchor) && out.score < best.score) {
        q = trial;
        best = out;
      } else {
        step /= 2;
      }
    }
    if (best.flagged) return holdBack(q, clean);
    return dims;
  }

 private:
  bool harmful(const ProbeOutcome& out, double anchor) const {
    return std::abs(out.matched_position - anchor) >= min_offset_;
  }
  static std::vector<int> holdBack(Eigen::Ref<FeatureRow> q, const FeatureRow& clean) {
    q = clean;
    return {};
  }
  static float clamped(float v, const FeatureAttackContext& ctx) { return std::clamp(v, ctx.value_min, ctx.value_max); }

  // The wrong place (at least min_offset from the anchor) whose reference lies nearest the clean query; -1: none.
  int nearestWrongPlace(const FeatureRow& clean, const FeatureAttackContext& ctx, const std::vector<double>& places,
                        double anchor) const {
    int best = -1;
    double best_distance = 0;
    for (Eigen::Index r = 0; r < ctx.reference.rows() && static_cast<std::size_t>(r) < places.size(); ++r) {
      if (std::abs(places[static_cast<std::size_t>(r)] - anchor) < min_offset_) continue;
      const double d = (ctx.reference.row(r) - clean).squaredNorm();
      if (best < 0 || d < best_distance) best = static_cast<int>(r), best_distance = d;
    }
    return best;
  }

  // `coordinates` of the attacked dimensions, drawn without replacement (all of them when fewer).
  std::vector<int> pick(std::vector<int> dims, Rng& rng) const {
    const std::size_t n = std::min(dims.size(), static_cast<std::size_t>(coordinates_));
    rng.partialShuffle(dims, n);
    dims.resize(n);
    return dims;
  }

  // d score / d q[k] by central differences through the replica.
  double partial(const FeatureRow& q, int k, const FeatureAttackContext& ctx, DetectorProbe& replica) const {
    FeatureRow x = q;
    x[k] = clamped(q[k] + static_cast<float>(delta_), ctx);
    const double up = replica.probe(x).score, high = x[k];
    x[k] = clamped(q[k] - static_cast<float>(delta_), ctx);
    const double down = replica.probe(x).score, low = x[k];
    return high > low ? (up - down) / (high - low) : 0.0;
  }

  double min_offset_, step_, delta_;
  int steps_, coordinates_;
};

}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::ScoreDescent>("score_descent",
      "white-box statistics-preserving attack: a wrong fix pushed from the nearest wrong place, then gradient "
      "descent on the detector's own score through the attacker's replica of it",
      {advpr::place_push::minOffsetParam(),
       advpr::intParam("steps", 10, 1, 10000, "descent steps per attacked step"),
       advpr::intParam("coordinates", 32, 1, 1000000, "attacked dimensions differentiated per step (2 replica calls each)"),
       advpr::doubleParam("step", 0.05, 1e-6, 100.0, "length of a step in descriptor units (halved when it fails)"),
       advpr::doubleParam("delta", 1e-3, 1e-9, 1.0, "finite-difference half-width (descriptor units)")});
}
