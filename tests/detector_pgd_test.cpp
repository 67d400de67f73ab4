// The detector-in-the-loss PGD (plugins/attacks/detector_pgd.cpp) on a small
// network of the test's own, against a detector of the test's own whose
// score grows along the very direction the oblivious attack moves the
// descriptor: at lambda 0 the attack is the oblivious PGD (fgsm, mode
// estimate) pixel for pixel (one probe: the final check); with the score in the loss it lands where the
// score is lower, within its probe budget; a flagged final image is not sent;
// a white box lands there through its replica alone.
#include <advpr/attack.hpp>

#include "../plugins/attacks/fgsm_core.hpp"
#include "conformance/conformance.hpp"
#include "small_torch_network.hpp"
#include "plugin/registry.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

namespace {

using namespace advpr;
namespace fs = std::filesystem;

using Describe = std::function<torch::Tensor(const cv::Mat&)>;

// score = <descriptor, w>: flagged above `threshold`; `budget` probes.
struct LinearScoreProbe final : DetectorProbe {
  torch::Tensor w;
  double threshold;
  Describe describe;
  int budget, used = 0;
  LinearScoreProbe(torch::Tensor w_, double t, Describe d, int b) : w(std::move(w_)), threshold(t), describe(std::move(d)), budget(b) {}
  ProbeOutcome judge(const torch::Tensor& q) {
    ++used;
    const double score = (q * w).sum().item<double>();
    return {0, 0.0, score > threshold, score};
  }
  ProbeOutcome probe(const FeatureRow& row) override {
    return judge(torch::from_blob(const_cast<float*>(row.data()), {row.size()}, torch::kFloat32).clone());
  }
  ProbeOutcome probeImage(const cv::Mat& image) override { return judge(describe(image)); }
  int remaining() const override { return budget - used; }
};

TEST(DetectorPgd, TradesTheLossForALowerDetectorScoreWithinItsBudget) {
  const fs::path model = fs::temp_directory_path() / fmt::format("advpr-detector-pgd-{}.pt", ::getpid());
  saveSmallNetwork(model);
  Registry registry;
  registry.loadDefault();
  const std::map<std::string, ParamValue> common{
      {"model", model.string()}, {"width", std::int64_t{24}}, {"height", std::int64_t{20}}, {"scale", 1.0 / 255},
      {"pooling", std::string("gem")}, {"epsilon", 12.0}, {"alpha", 3.0}, {"steps", std::int64_t{8}},
      {"negative_gap", std::int64_t{3}}};
  auto make = [&](const std::string& name, std::map<std::string, ParamValue> extra) {
    extra.insert(common.begin(), common.end());
    return registry.create<Attack>(name, Params::resolve(registry.find(PluginKind::Attack, name)->info.params, extra, "test"));
  };
  std::vector<cv::Mat> reference, query;
  std::vector<double> places;
  for (int r = 0; r < 12; ++r) reference.push_back(conformance::randomImage(20, 24, 100 + r)), places.push_back(r);
  for (int i = 0; i < 3; ++i) query.push_back(conformance::randomImage(20, 24, 1 + i));
  const ImageAttackContext ctx{reference, query, 2, 1.0};
  torch::jit::Module net = torch::jit::load(model.string());
  const fgsm::Network forward = [&](const torch::Tensor& x) { return net.forward({x}).toTensor(); };
  const fgsm::Preprocessing pre = fgsm::preprocessingFrom(
      Params::resolve(registry.find(PluginKind::Attack, "detector_pgd")->info.params, common, "test"));
  const Describe describe = [&](const cv::Mat& m) {
    torch::NoGradGuard no_grad;
    return fgsm::describe(forward, pre, fgsm::toTensor(m).unsqueeze(0))[0];
  };
  // The oblivious PGD, and the detector-in-the-loss PGD at lambda 0: the same pixels.
  cv::Mat oblivious = query[2].clone(), blind = query[2].clone();
  Rng rng_a(3), rng_b(3);
  make("fgsm", {{"mode", std::string("estimate")}, {"negative_gap", std::int64_t{3}}})->attackImage(oblivious, ctx, rng_a);
  const torch::Tensor clean = describe(query[2]), moved = describe(oblivious);
  const torch::Tensor w = (moved - clean) / (moved - clean).norm();
  const double clean_score = (clean * w).sum().item<double>(), oblivious_score = (moved * w).sum().item<double>();
  ASSERT_GT(oblivious_score, clean_score);
  LinearScoreProbe unused(w, 1e9, describe, 1);
  AdaptiveAttackContext a;
  a.reference_position = &places;
  a.probe = &unused;
  make("detector_pgd", {{"lambda", 0.0}})->attackAdaptiveImage(blind, ctx, a, rng_b);
  cv::Mat differ;
  cv::absdiff(blind, oblivious, differ);
  EXPECT_LE(cv::countNonZero(differ.reshape(1)), 3) << "lambda 0 is the oblivious PGD";
  EXPECT_EQ(unused.used, 1) << "lambda 0 spends only the final image's check";
  // One step is FGSM for both: a step of epsilon (the PGD loop is fgsm's own).
  cv::Mat fgsm_step = query[2].clone(), blind_step = query[2].clone();
  Rng rng_g(3), rng_h(3);
  const std::map<std::string, ParamValue> one_step{{"steps", std::int64_t{1}}};
  auto fgsm_params = one_step;
  fgsm_params.emplace("mode", std::string("estimate"));
  make("fgsm", fgsm_params)->attackImage(fgsm_step, ctx, rng_g);
  auto pgd_params = one_step;
  pgd_params.emplace("lambda", 0.0);
  make("detector_pgd", pgd_params)->attackAdaptiveImage(blind_step, ctx, a, rng_h);
  EXPECT_EQ(cv::norm(fgsm_step, query[2], cv::NORM_INF), 12.0);
  cv::absdiff(blind_step, fgsm_step, differ);
  EXPECT_LE(cv::countNonZero(differ.reshape(1)), 3) << "at steps 1 both take one step of epsilon";
  // With the score in the loss, halfway between the clean and the oblivious score flags.
  const int budget = 1 + 8 * 2 * 4;
  LinearScoreProbe probe(w, 0.5 * (clean_score + oblivious_score), describe, budget);
  a.probe = &probe;
  cv::Mat evasive = query[2].clone();
  Rng rng_c(3);
  const auto locations = make("detector_pgd", {{"lambda", 2.0}, {"directions", std::int64_t{4}}})
                             ->attackAdaptiveImage(evasive, ctx, a, rng_c);
  EXPECT_EQ(probe.used, budget);
  ASSERT_EQ(locations.size(), 20u * 24u) << "the final image passed the probe: it is sent";
  EXPECT_LE(cv::norm(evasive, query[2], cv::NORM_INF), 12.0);
  const torch::Tensor landed = describe(evasive);
  const double evasive_score = (landed * w).sum().item<double>();
  EXPECT_LT(evasive_score, 0.5 * (clean_score + oblivious_score)) << clean_score << " / " << oblivious_score;
  // It still moved the descriptor away from the clean one.
  EXPECT_GT((landed - clean).norm().item<double>(), 0.1 * (moved - clean).norm().item<double>());
  // A probe that flags the final image: the camera's image goes through untouched.
  LinearScoreProbe strict(w, -1e9, describe, budget);
  a.probe = &strict;
  cv::Mat held = query[2].clone();
  Rng rng_d(3);
  EXPECT_TRUE(make("detector_pgd", {{"lambda", 2.0}, {"directions", std::int64_t{4}}})
                  ->attackAdaptiveImage(held, ctx, a, rng_d).empty());
  EXPECT_EQ(cv::norm(held, query[2], cv::NORM_INF), 0.0);
  // A white box differentiates its own replica of the detector (every
  // coordinate, uncounted) and spends no probe of the robot: it needs none.
  LinearScoreProbe replica(w, 0.5 * (clean_score + oblivious_score), describe, 1 << 30);
  AdaptiveAttackContext white;
  white.threat = ThreatModel::WhiteBox;
  white.reference_position = &places;
  white.replica = &replica;
  cv::Mat white_box = query[2].clone();
  Rng rng_e(3);
  ASSERT_EQ(make("detector_pgd", {{"lambda", 2.0}})->attackAdaptiveImage(white_box, ctx, white, rng_e).size(), 20u * 24u);
  const double white_score = (describe(white_box) * w).sum().item<double>();
  EXPECT_LT(white_score, 0.5 * (clean_score + oblivious_score)) << clean_score << " / " << oblivious_score;
  EXPECT_EQ(replica.used, 8 * 2 * w.size(0) + 1) << "a central difference along every coordinate, every step";
  LinearScoreProbe sparse(w, 0.5 * (clean_score + oblivious_score), describe, 1 << 30);
  white.replica = &sparse;
  cv::Mat block = query[2].clone();
  Rng rng_i(3);
  make("detector_pgd", {{"lambda", 2.0}, {"coordinates", std::int64_t{4}}})->attackAdaptiveImage(block, ctx, white, rng_i);
  EXPECT_EQ(sparse.used, 8 * 2 * 4 + 1) << "coordinates: 4 -- four central differences a step, and the final check";
  // Without a detector to differentiate, the white box is the oblivious PGD.
  white.replica = nullptr;
  cv::Mat undefended = query[2].clone();
  Rng rng_f(3);
  make("detector_pgd", {{"lambda", 2.0}})->attackAdaptiveImage(undefended, ctx, white, rng_f);
  cv::absdiff(undefended, oblivious, differ);
  EXPECT_LE(cv::countNonZero(differ.reshape(1)), 3);
  fs::remove(model);
}

}  // namespace
