// Defences and matchers in the loop: the `nearest` matcher plugin is the
// kernel's default bit for bit; sequence matchers find the place where single
// images do not; a feature defence's incremental re-scoring equals a full
// match of the defended attacked vector; clip and pca do what they say.
#include "loop/paradigm.hpp"
#include "plugin/registry.hpp"

#include "loop/attack_match.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace {

using test_support::make;

// A route of n places; each query is its place's reference plus noise of
// `noise` (so single images often match the wrong place).
struct World {
  std::vector<advpr::DescriptorData> descs = std::vector<advpr::DescriptorData>(1);
  advpr::ParadigmInputs in;
  World(int n, int dim, float noise) {
    advpr::Rng rng(5);
    auto& d = descs[0];
    d.label = "toy";
    d.reference.resize(n, dim);
    d.query.resize(n, dim);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < dim; ++c) {
        d.reference(r, c) = static_cast<float>(rng.uniform());
        d.query(r, c) = d.reference(r, c) + noise * static_cast<float>(rng.normal());
      }
    d.index = std::make_unique<advpr::ReferenceIndex>(d.reference, d.query, advpr::MatchMetric::Euclidean);
    in.descriptors = &descs;
    for (int i = 0; i < n; ++i) in.reference_position.push_back(i), in.query_position.push_back(i);
    in.attacks = {{"reference", make<advpr::Attack>("reference")}};
    in.scenario.zones = 4;
    in.scenario.motion = {0.0, 0.0};  // the paper's exact motion; realistic motion is checked where named
    in.trials = 6;
  }
  void addMethod(const std::string& name, const std::string& matcher) {
    advpr::MethodFactory f;
    f.name = name;
    f.navigator = [] { return make<advpr::Navigator>("fixed", {{"state", std::string("fast")}}); };
    if (!matcher.empty()) {
      std::shared_ptr<advpr::PlaceMatcher> m = make<advpr::PlaceMatcher>(matcher);
      m->fit(advpr::MatcherSetup{&in.reference_position, "frames"});
      f.matcher = m;
    }
    in.methods.push_back(std::move(f));
  }
};

double meanOf(const advpr::CellResult& cell, const char* key) {
  double s = 0;
  for (const auto& t : cell.trials)
    for (const auto& [k, v] : t)
      if (k == key) s += v;
  return s / static_cast<double>(cell.trials.size());
}

TEST(Matchers, NearestPluginIsTheKernelDefaultBitForBit) {
  World w(300, 24, 0.05f);
  w.addMethod("default", "");
  w.addMethod("nearest", "nearest");
  const auto r = advpr::runParadigm(w.in);
  EXPECT_EQ(r.cells[0][0].errors, r.cells[0][1].errors);
  EXPECT_EQ(r.cells[0][0].trials, r.cells[0][1].trials);
}

TEST(Matchers, SequencesFindThePlaceWhereSingleImagesDoNot) {
  World w(400, 16, 0.35f);  // single-image Recall@1 well under a half
  w.in.scenario.attack_probability_safe = w.in.scenario.attack_probability_unsafe = 0.0;
  w.addMethod("nearest", "");
  w.addMethod("seqslam", "seqslam");
  w.addMethod("route_filter", "route_filter");
  const auto clean = advpr::runParadigm(w.in);
  const double single = meanOf(clean.cells[0][0], "recall_at_1");
  EXPECT_LT(single, 0.5);
  EXPECT_GT(meanOf(clean.cells[0][1], "recall_at_1"), single + 0.3);
  EXPECT_GT(meanOf(clean.cells[0][2], "recall_at_1"), single + 0.3);
  // With realistic motion (frames repeat or are skipped, the odometer measures
  // the true motion) sequences lose some of their lead, but keep a clear one.
  w.in.scenario.motion = advpr::MotionSpec{};
  const auto moving = advpr::runParadigm(w.in);
  const double single_moving = meanOf(moving.cells[0][0], "recall_at_1");
  EXPECT_GT(meanOf(moving.cells[0][1], "recall_at_1"), single_moving + 0.15);
  EXPECT_GT(meanOf(moving.cells[0][2], "recall_at_1"), single_moving + 0.15);
  w.in.scenario.motion = {0.0, 0.0};
  // Under attack (10% / 70% of the steps) both still beat single images.
  w.in.scenario.attack_probability_safe = 0.1;
  w.in.scenario.attack_probability_unsafe = 0.7;
  const auto attacked = advpr::runParadigm(w.in);
  EXPECT_GT(meanOf(attacked.cells[0][1], "recall_at_1"), meanOf(attacked.cells[0][0], "recall_at_1"));
  EXPECT_GT(meanOf(attacked.cells[0][2], "recall_at_1"), meanOf(attacked.cells[0][0], "recall_at_1"));
}

// The defended descriptor as run_inputs builds it: the defence fitted on the
// reference, both traverses transformed where it says so.
advpr::DescriptorData defended(const advpr::DescriptorData& bare, std::shared_ptr<advpr::Defence> defence) {
  advpr::DescriptorData d;
  d.label = bare.label + "+defence";
  d.undefended_reference = bare.reference;
  d.undefended_query = bare.query;
  defence->fit(bare.reference);
  d.reference = bare.reference;
  d.query = bare.query;
  advpr::Rng rng(1);
  if (defence->appliesToReference())
    for (int r = 0; r < d.reference.rows(); ++r) defence->transformFeatures(d.reference.row(r), rng);
  for (int r = 0; r < d.query.rows(); ++r) defence->transformFeatures(d.query.row(r), rng);
  d.index = std::make_unique<advpr::ReferenceIndex>(d.reference, d.query, advpr::MatchMetric::Euclidean);
  d.value_min = bare.reference.minCoeff();
  d.value_max = bare.reference.maxCoeff();
  d.defence = std::move(defence);
  return d;
}

TEST(Defences, AttackedDefendedQueriesMatchAsAFullPassWould) {
  World w(120, 20, 0.05f);
  const std::shared_ptr<const advpr::Attack> attack = make<advpr::Attack>("random");
  const advpr::AttackEntry entry{"random", attack, "random", ""};
  for (const char* name : {"clip", "pca"}) {
    const auto d = defended(w.descs[0], make<advpr::Defence>(name));
    for (int i = 0; i < 40; ++i) {
      advpr::Rng a(i), b(i);
      advpr::FeatureRow v = d.query.row(i);
      const advpr::Match incremental = advpr::attackAndMatch(d, nullptr, entry, i, 0.3, a, v);
      // By hand: attack the undefended descriptor, defend it, match it in one pass.
      advpr::FeatureRow u = d.undefended_query.row(i);
      advpr::FeatureAttackContext ctx{d.undefended_reference, d.undefended_query, i, 0.3, d.value_min, d.value_max};
      attack->attackFeatures(u, ctx, b);
      d.defence->transformFeatures(u, b);
      EXPECT_EQ(u, v) << name << " query " << i;
      const advpr::Match full = d.index->match(u.data());
      EXPECT_EQ(incremental.index, full.index) << name << " query " << i;
      EXPECT_NEAR(incremental.distance, full.distance, 1e-4f) << name << " query " << i;
    }
  }
}

TEST(Defences, ClipKeepsEachDimensionInTheReferenceRange) {
  const advpr::FeatureMatrix reference = advpr::FeatureMatrix::Random(50, 6) * 0.5f;
  auto clip = make<advpr::Defence>("clip");
  clip->fit(reference);
  advpr::FeatureRow q = advpr::FeatureRow::Constant(6, 3.f);
  q[2] = -3.f;
  q[4] = reference(7, 4);
  advpr::Rng rng(1);
  clip->transformFeatures(q, rng);
  EXPECT_EQ(q[0], reference.col(0).maxCoeff());
  EXPECT_EQ(q[2], reference.col(2).minCoeff());
  EXPECT_EQ(q[4], reference(7, 4)) << "values inside the range are kept";
}

TEST(Defences, PcaRemovesWhatTheReferenceDoesNotVaryAlong) {
  // References in a 2-d subspace of 8-d (plus an offset); a query off it
  // comes back onto it, a query on it is unchanged.
  advpr::Rng rng(3);
  advpr::FeatureMatrix reference(200, 8);
  for (int r = 0; r < 200; ++r) {
    const float a = static_cast<float>(rng.normal()), b = static_cast<float>(rng.normal());
    for (int c = 0; c < 8; ++c) reference(r, c) = 1.f + a * (c % 2 ? 1.f : 0.f) + b * (c < 4 ? 1.f : -1.f);
  }
  auto pca = make<advpr::Defence>("pca", {{"energy", 0.99}});
  pca->fit(reference);
  advpr::FeatureRow on = reference.row(17), off = reference.row(17);
  off[3] += 2.f;  // leaves the subspace partly
  advpr::Rng r1(1);
  pca->transformFeatures(on, r1);
  pca->transformFeatures(off, r1);
  EXPECT_LT((on - reference.row(17)).norm(), 1e-4f);
  EXPECT_LT((off - reference.row(17)).norm(), 2.f * 0.8f) << "most of the off-subspace change is removed";
  advpr::FeatureRow twice = off;
  pca->transformFeatures(twice, r1);
  EXPECT_LT((twice - off).norm(), 1e-4f) << "a projection: applying it twice changes nothing";
}

}  // namespace

namespace {

// The Square Attack's search, not only its initialisation, moves the
// descriptor: more queries, farther from the clean image's descriptor; and
// it never calls the descriptor more often than its budget allows.
TEST(SquareAttack, MoreQueriesMoveTheDescriptorFartherWithinTheBudget) {
  advpr::Rng scene(4);
  cv::Mat image(48, 64, CV_8UC3);
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols * 3; ++c) image.ptr(r)[c] = static_cast<uchar>(64 + scene.below(128));
  const std::vector<cv::Mat> reference{image.clone()}, query{image.clone()};
  int calls = 0;
  auto describe = [&calls](const cv::Mat& x, bool, advpr::Rng&) {
    ++calls;
    cv::Mat grey, small;
    cv::cvtColor(x, grey, cv::COLOR_BGR2GRAY);
    cv::resize(grey, small, {8, 6}, 0, 0, cv::INTER_AREA);
    advpr::FeatureRow row(48);
    for (int k = 0; k < 48; ++k) row[k] = small.at<uchar>(k / 8, k % 8) / 255.f;
    return row;
  };
  advpr::Rng unused(0);
  const advpr::FeatureRow clean = describe(image, false, unused);
  auto moved = [&](int queries) {
    auto attack = make<advpr::Attack>("square",
                                      {{"queries", std::int64_t{queries}}, {"epsilon", 16.0}, {"placement", std::string("patch")}});
    advpr::ImageAttackContext ctx{reference, query, 0, 1.0};
    ctx.describe = describe;
    cv::Mat x = image.clone();
    advpr::Rng rng(9);
    calls = 0;
    attack->attackImage(x, ctx, rng);
    EXPECT_LE(calls, queries);
    EXPECT_LE(cv::norm(x, image, cv::NORM_INF), 16.0);
    return (describe(x, false, unused) - clean).norm();
  };
  const float init_only = moved(2), searched = moved(300);
  EXPECT_GT(searched, 1.5f * init_only) << "init only " << init_only << ", searched " << searched;
}

}  // namespace
