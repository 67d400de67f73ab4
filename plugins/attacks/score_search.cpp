// A detector-aware statistics-preserving attack (issue 39): it wants a
// wrong fix -- the VPR match at least `min_offset` from where the robot's own
// pose and odometry put it -- whose query the deployed detector finds as
// clean-looking as it can. Integrity monitors and feature statistics flag
// the shape of the distance row an oblivious attack leaves (a too-sharp or
// too-flat minimum, a wide valley); this attack lets the detector's score
// choose the shape, by random search over its own parameters:
// - which wrong place to push toward (a reference at least min_offset away),
// - how far toward it (`strength` in [min_strength, 1]: a blend of the query
//   and that reference, so the new minimum is no sharper than it must be),
// - on what share of dimensions (the entry's fraction times [1, max_spread]).
// Each candidate is a probe of the deployed robot (its match and its
// detector's flag and score; black box, within the entry's query_budget).
// The first `explore` share of the budget samples fresh candidates, the rest
// refine the best so far (smaller steps around its strength and share, the
// same place). It sends the harmful candidate the detector scored lowest
// among the unflagged ones (else the query clean: an attacker who would be
// caught holds back). White box: the same search (it cannot run another
// plugin's detector, so it needs a budget too).
#include "place_push.hpp"

#include <advpr/error.hpp>

#include <algorithm>
#include <cmath>
#include <optional>

namespace advpr {
namespace {

class ScoreSearch : public Attack {
 public:
  explicit ScoreSearch(const Params& p)
      : min_offset_(p.getDouble("min_offset")), min_strength_(p.getDouble("min_strength")),
        max_spread_(p.getDouble("max_spread")), explore_(p.getDouble("explore")) {}
  AttackSpace space() const override { return AttackSpace::Feature; }
  bool detectorAware() const override { return true; }

  std::vector<int> attackAdaptive(Eigen::Ref<FeatureRow> q, const FeatureAttackContext& ctx,
                                  const AdaptiveAttackContext& a, Rng& rng) const override {
    if (!a.probe) fail("score_search searches by probing the deployed robot: give its entry a query_budget");
    const std::vector<double>& places = *a.reference_position;
    const FeatureRow clean = q;
    const double anchor = place_push::anchorOf(clean, ctx, a);
    std::vector<int> wrong;  // the places it may push toward
    for (std::size_t k = 0; k < places.size() && k < static_cast<std::size_t>(ctx.reference.rows()); ++k)
      if (std::abs(places[k] - anchor) >= min_offset_) wrong.push_back(static_cast<int>(k));
    if (wrong.empty()) {
      q = clean;
      return {};
    }
    const int budget = a.probe->remaining();
    const int exploring = std::max(1, static_cast<int>(std::ceil(explore_ * budget)));
    std::optional<Candidate> best;
    for (int k = 0; a.probe->remaining() > 0; ++k) {
      const Candidate c = k < exploring || !best ? fresh(wrong, ctx, rng) : refined(*best, ctx, rng);
      place_push::pushToward(q, clean, ctx, c.source, c.share, c.strength);
      const ProbeOutcome out = a.probe->probe(FeatureRow(q));
      if (out.flagged || std::abs(out.matched_position - anchor) < min_offset_) continue;
      if (!best || out.score < best->score) best = Candidate{c.source, c.strength, c.share, out.score};
    }
    if (!best) {
      q = clean;
      return {};
    }
    return place_push::pushToward(q, clean, ctx, best->source, best->share, best->strength);
  }

 private:
  struct Candidate {
    int source = 0;
    double strength = 1.0, share = 0.1, score = 0.0;
  };
  Candidate fresh(const std::vector<int>& wrong, const FeatureAttackContext& ctx, Rng& rng) const {
    Candidate c;
    c.source = wrong[rng.below(wrong.size())];
    c.strength = min_strength_ + (1.0 - min_strength_) * rng.uniform();
    c.share = std::min(1.0, ctx.fraction * (1.0 + (max_spread_ - 1.0) * rng.uniform()));
    return c;
  }
  // The best candidate's place, its strength and share moved by up to a quarter of their ranges.
  Candidate refined(const Candidate& best, const FeatureAttackContext& ctx, Rng& rng) const {
    Candidate c = best;
    c.strength = std::clamp(best.strength + 0.25 * (1.0 - min_strength_) * (2 * rng.uniform() - 1), min_strength_, 1.0);
    const double top = std::min(1.0, ctx.fraction * max_spread_);
    c.share = std::clamp(best.share + 0.25 * (top - ctx.fraction) * (2 * rng.uniform() - 1), ctx.fraction, top);
    return c;
  }

  double min_offset_, min_strength_, max_spread_, explore_;
};

}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::ScoreSearch>("score_search",
      "detector-aware statistics-preserving attack: searches place, strength and share for the wrong fix the "
      "deployed detector scores lowest (needs a query_budget)",
      {advpr::place_push::minOffsetParam(),
       advpr::doubleParam("min_strength", 0.3, 0.0, 1.0, "the weakest blend toward the chosen reference searched"),
       advpr::doubleParam("max_spread", 3.0, 1.0, 100.0, "the widest share searched, as a multiple of the fraction"),
       advpr::doubleParam("explore", 0.5, 0.0, 1.0, "share of the budget spent on fresh candidates (the rest refines)")});
}
