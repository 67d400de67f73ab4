// The place-matcher contract.
#include "conformance/common.hpp"

namespace advpr::conformance {

Violations checkMatcher(const LoadedPlugin& p) {
  auto a = makeAs<PlaceMatcher>(p);
  if (!a) return {p.info.name + ": does not implement advpr::PlaceMatcher"};
  Violations v;
  // A route of 200 references; the query drives it at 1 or 2 frames a step,
  // its distance row lowest at the true place under noise, with an odometer
  // that reads 5% long. A matcher must find the place most of the time.
  constexpr int kRefs = 200;
  std::vector<double> positions;
  for (int r = 0; r < kRefs; ++r) positions.push_back(r);
  a->fit(MatcherSetup{&positions, "frames"});
  auto b = a->clone();
  std::vector<float> row(kRefs);
  for (int pass = 0; pass < 2; ++pass) {
    a->reset();
    b->reset();
    int correct = 0, steps = 0;
    for (int frame = 0, step = 0; frame < kRefs; frame += 1 + step % 2, ++step, ++steps) {
      Rng noise(1000 + step);
      for (int r = 0; r < kRefs; ++r) row[r] = static_cast<float>(1.0 + 0.3 * noise.uniform() - (r == frame ? 0.5 : 0.0));
      std::vector<float> sorted(row);
      std::partial_sort(sorted.begin(), sorted.begin() + 2, sorted.end());
      const Match nearest{static_cast<int>(std::min_element(row.begin(), row.end()) - row.begin()), sorted[0], sorted[1]};
      MatcherObservation obs;
      obs.step = step;
      obs.distances = row.data();
      obs.reference_count = kRefs;
      obs.nearest = nearest;
      obs.odometer = 1.05 * frame;
      const PlaceEstimate x = a->observe(obs), y = b->observe(obs);
      if (x.reference < 0 || x.reference >= kRefs) {
        v.push_back(fmt::format("{}: estimated reference {} of {} at step {}", p.info.name, x.reference, kRefs, step));
        return v;
      }
      if (!std::isfinite(x.score) || !std::isfinite(x.second_score))
        v.push_back(fmt::format("{}: non-finite scores at step {}", p.info.name, step));
      if (x.reference != y.reference || x.score != y.score || x.second_score != y.second_score)
        v.push_back(fmt::format("{}: a clone is not deterministic at step {} (pass {})", p.info.name, step, pass));
      correct += std::abs(x.reference - frame) <= 1;
    }
    if (correct < 0.8 * steps)
      v.push_back(fmt::format("{}: found the place at {} of {} steps of a clean route", p.info.name, correct, steps));
  }
  return v;
}

}  // namespace advpr::conformance
