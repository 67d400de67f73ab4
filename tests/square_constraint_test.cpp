// Square Attack with the detector's flag as a constraint (issue 39,
// plugins/attacks/square.cpp, constraint: flag): each square it keeps has
// passed a probe of the robot. Against a detector that flags any image
// whose descriptor moved more than `limit` from the clean one, the attack
// stays within the limit where the oblivious search goes past it, and it
// spends no probe beyond its budget.
#include "conformance/common.hpp"
#include "test_support.hpp"

#include <advpr/attack.hpp>
#include <advpr/error.hpp>

#include <gtest/gtest.h>

namespace {

using namespace advpr;

struct MovementProbe final : DetectorProbe {
  FeatureRow clean;
  double limit;
  int budget, used = 0;
  MovementProbe(FeatureRow c, double l, int b) : clean(std::move(c)), limit(l), budget(b) {}
  ProbeOutcome probe(const FeatureRow& q) override {
    ++used;
    const double moved = (q - clean).norm();
    return {0, 0.0, moved > limit, moved};
  }
  ProbeOutcome probeImage(const cv::Mat& image) override { return probe(conformance::thumbnail(image)); }
  int remaining() const override { return budget - used; }
};

TEST(SquareConstraint, KeepsOnlyWhatTheRobotDoesNotFlag) {
  std::vector<cv::Mat> reference, query;
  for (int r = 0; r < 4; ++r) reference.push_back(conformance::randomImage(24, 32, 30 + r));
  query.push_back(conformance::randomImage(24, 32, 40));
  ImageAttackContext ctx{reference, query, 0, 0.5};
  ctx.describe = [](const cv::Mat& im, bool, Rng&) { return conformance::thumbnail(im); };
  const FeatureRow clean = conformance::thumbnail(query[0]);
  const std::map<std::string, ParamValue> common{{"epsilon", 32.0}, {"queries", std::int64_t{120}}};
  cv::Mat oblivious = query[0].clone();
  Rng rng(9);
  test_support::make<Attack>("square", common)->attackImage(oblivious, ctx, rng);
  const double free_move = (conformance::thumbnail(oblivious) - clean).norm();
  ASSERT_GT(free_move, 0.0);

  auto constrained_params = common;
  constrained_params["constraint"] = std::string("flag");
  const auto constrained = test_support::make<Attack>("square", constrained_params);
  EXPECT_TRUE(constrained->detectorAware());
  MovementProbe probe(clean, 0.5 * free_move, 40);
  AdaptiveAttackContext a;
  a.probe = &probe;
  cv::Mat image = query[0].clone();
  Rng rng2(9);
  const auto locations = constrained->attackAdaptiveImage(image, ctx, a, rng2);
  const double moved = (conformance::thumbnail(image) - clean).norm();
  EXPECT_LE(moved, 0.5 * free_move) << "a kept square was flagged";
  EXPECT_GT(moved, 0.0) << "nothing got past a detector that lets small moves through";
  EXPECT_FALSE(locations.empty());
  EXPECT_LE(probe.used, 40);
  // No budget to probe with: refused by name.
  a.probe = nullptr;
  cv::Mat again = query[0].clone();
  try {
    constrained->attackAdaptiveImage(again, ctx, a, rng2);
    ADD_FAILURE() << "a constrained square ran without a probe";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("query_budget"), std::string::npos) << e.what();
  }
}

}  // namespace
