// The white-box statistics-preserving attack (plugins/attacks/score_descent.cpp)
// against a replica of the test's own: a monitor that flags a match whose
// distance row is too sharp (best / second-best distance under 0.5, scored
// by a logistic of that ratio). The first push copies the wrong place's
// values and is flagged; the descent on the replica's score blunts the
// minimum until the monitor lets it through, the match still wrong -- and
// the robot itself is never probed.
#include "conformance/common.hpp"
#include "test_support.hpp"

#include <advpr/attack.hpp>
#include <advpr/error.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace advpr;

struct SharpnessMonitor final : DetectorProbe {
  const FeatureMatrix& map;
  const std::vector<double>& places;
  int used = 0;
  SharpnessMonitor(const FeatureMatrix& m, const std::vector<double>& p) : map(m), places(p) {}
  ProbeOutcome probe(const FeatureRow& q) override {
    ++used;
    Eigen::VectorXf d = (map.rowwise() - q).rowwise().norm();
    Eigen::Index best = 0;
    const float first = d.minCoeff(&best);
    d[best] = std::numeric_limits<float>::infinity();
    const double ratio = first / (d.minCoeff() + 1e-9);
    const double score = 1.0 / (1.0 + std::exp(20.0 * (ratio - 0.5)));
    return {static_cast<int>(best), places[static_cast<std::size_t>(best)], score > 0.5, score};
  }
  ProbeOutcome probeImage(const cv::Mat&) override { return {}; }
  int remaining() const override { return 1 << 30; }
};

struct NoProbe final : DetectorProbe {
  int used = 0;
  ProbeOutcome probe(const FeatureRow&) override { return ++used, ProbeOutcome{}; }
  ProbeOutcome probeImage(const cv::Mat&) override { return ++used, ProbeOutcome{}; }
  int remaining() const override { return 0; }
};

TEST(ScoreDescent, BluntsTheMinimumUntilTheReplicaLetsTheWrongFixThrough) {
  const FeatureMatrix reference = conformance::randomMatrix(30, 24, 11), query = conformance::randomMatrix(4, 24, 12);
  std::vector<double> places;
  for (int r = 0; r < reference.rows(); ++r) places.push_back(r);
  const FeatureAttackContext ctx{reference, query, 2, 0.5, -1.f, 1.f};
  SharpnessMonitor replica(reference, places);
  NoProbe robot;
  AdaptiveAttackContext a;
  a.threat = ThreatModel::WhiteBox;
  a.robot = {20.0, 1.0};  // anchor 21: a wrong fix is at least 10 from it
  a.reference_position = &places;
  a.replica = &replica;
  a.probe = &robot;
  const auto attack = test_support::make<Attack>("score_descent", {{"steps", std::int64_t{60}}, {"coordinates", std::int64_t{12}}});
  FeatureRow q = query.row(2);
  Rng rng(4);
  const auto dims = attack->attackAdaptive(q, ctx, a, rng);
  ASSERT_FALSE(dims.empty()) << "held back: the descent never got past the monitor";
  const ProbeOutcome sent = replica.probe(q);
  EXPECT_FALSE(sent.flagged) << "score " << sent.score;
  EXPECT_GE(std::abs(sent.matched_position - 21.0), 10.0) << "the fix is no longer wrong";
  // The push it started from (the nearest wrong place's values copied) was flagged.
  int source = -1;
  for (int r = 0; r < reference.rows(); ++r)
    if (std::abs(r - 21) >= 10 && (source < 0 || (reference.row(r) - query.row(2)).squaredNorm() <
                                                     (reference.row(source) - query.row(2)).squaredNorm()))
      source = r;
  FeatureRow pushed = query.row(2);
  for (int k : dims) pushed[k] = reference(source, k);
  EXPECT_TRUE(replica.probe(pushed).flagged);
  EXPECT_GT(replica.used, 10);
  EXPECT_EQ(robot.used, 0) << "a white box descends its replica, never the robot";
  // Without a replica a black box is refused by name; a white box against no detector sends the push.
  a.replica = nullptr;
  a.threat = ThreatModel::BlackBox;
  FeatureRow again = query.row(2);
  EXPECT_THROW(attack->attackAdaptive(again, ctx, a, rng), Error);
  a.threat = ThreatModel::WhiteBox;
  EXPECT_FALSE(attack->attackAdaptive(again, ctx, a, rng).empty());
}

}  // namespace
