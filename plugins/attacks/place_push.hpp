// What the detector-aware feature attacks share: where the attacker thinks
// the robot is, which reference lies at a chosen place, and how a query is
// pushed toward that reference (a reference-based attack toward a chosen
// place, on the dimensions where the two differ most).
#pragma once
#include <advpr/attack.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace advpr::place_push {

// The harm a statistics-preserving attack wants (score_search, score_descent).
inline ParamSpec minOffsetParam() {
  return doubleParam("min_offset", 10.0, 1e-6, 1e9,
                     "harm wanted: the match at least this far from the robot's pose + odometry (route units)");
}

// The reference nearest the clean query (the attacker reads the map and its camera's query).
inline int nearestReference(const FeatureRow& query, const FeatureAttackContext& ctx) {
  Eigen::Index best = 0;
  (ctx.reference.rowwise() - query).rowwise().squaredNorm().minCoeff(&best);
  return static_cast<int>(best);
}

// Where the robot's own pose and odometry put it: its last fix plus the
// distance driven since, or (before its first fix) the clean query's place.
inline double anchorOf(const FeatureRow& clean, const FeatureAttackContext& ctx, const AdaptiveAttackContext& a) {
  return a.robot.last_fix ? *a.robot.last_fix + a.robot.odometry : (*a.reference_position)[nearestReference(clean, ctx)];
}

// The reference whose place lies nearest `target`.
inline int referenceAt(const std::vector<double>& places, double target) {
  const auto it = std::min_element(places.begin(), places.end(),
                                   [&](double x, double y) { return std::abs(x - target) < std::abs(y - target); });
  return static_cast<int>(it - places.begin());
}

// `q` = the clean query moved `strength` of the way toward reference
// `source` on the `share` of dimensions where they differ most (strength 1:
// those values copied); returns the dimensions written, sorted.
inline std::vector<int> pushToward(Eigen::Ref<FeatureRow> q, const FeatureRow& clean, const FeatureAttackContext& ctx,
                                   int source, double share, double strength = 1.0) {
  q = clean;
  const auto values = ctx.reference.row(source);
  const int dim = static_cast<int>(q.size());
  const int count = std::clamp(static_cast<int>(std::ceil(share * dim)), 1, dim);
  std::vector<int> order(static_cast<std::size_t>(dim));
  std::iota(order.begin(), order.end(), 0);
  const auto gap = [&](int k) { return std::abs(values[k] - clean[k]); };
  std::partial_sort(order.begin(), order.begin() + count, order.end(),
                    [&](int x, int y) { return gap(x) > gap(y) || (gap(x) == gap(y) && x < y); });
  order.resize(static_cast<std::size_t>(count));
  std::sort(order.begin(), order.end());
  const auto s = static_cast<float>(strength);
  for (int loc : order) q[loc] = strength >= 1.0 ? values[loc] : clean[loc] + s * (values[loc] - clean[loc]);
  return order;
}

}  // namespace advpr::place_push
