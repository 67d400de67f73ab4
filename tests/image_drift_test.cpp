// The image-space carry-off (plugins/attacks/image_drift.cpp) on a small
// network of the test's own: as a white box against temporal consistency it
// pulls the image's descriptor toward the map's image at the place the
// detector's allowance reaches, within epsilon, on the pixels it reports;
// as a black box it probes images within its budget.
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

// A probe that flags every image it is sent: the black box must hold back.
struct FlaggingProbe final : DetectorProbe {
  int used = 0;
  ProbeOutcome probe(const FeatureRow&) override { return {0, 0.0, false, 0.0}; }
  ProbeOutcome probeImage(const cv::Mat&) override {
    ++used;
    return {0, 0.0, true, 1.0};
  }
  int remaining() const override { return 3 - used; }
};

TEST(ImageDrift, PullsTheDescriptorTowardThePlaceTheAllowanceReaches) {
  const fs::path model = fs::temp_directory_path() / fmt::format("advpr-image-drift-{}.pt", ::getpid());
  saveSmallNetwork(model);
  Registry registry;
  registry.loadDefault();
  const auto* plugin = registry.find(PluginKind::Attack, "image_drift");
  ASSERT_NE(plugin, nullptr);
  const std::map<std::string, ParamValue> given{
      {"model", model.string()}, {"width", std::int64_t{24}}, {"height", std::int64_t{20}}, {"scale", 1.0 / 255},
      {"pooling", std::string("gem")}, {"epsilon", 12.0}, {"alpha", 3.0}, {"steps", std::int64_t{8}}};
  const Params params = Params::resolve(plugin->info.params, given, "test");
  const auto attack = registry.create<Attack>("image_drift", params);
  std::vector<cv::Mat> reference, query;
  std::vector<double> places;
  for (int r = 0; r < 12; ++r) reference.push_back(conformance::randomImage(20, 24, 100 + r)), places.push_back(r);
  for (int i = 0; i < 3; ++i) query.push_back(conformance::randomImage(20, 24, 1 + i));
  const auto* temporal = registry.find(PluginKind::Detector, "temporal_consistency");
  ASSERT_NE(temporal, nullptr);
  const Params detector = Params::resolve(temporal->info.params, {{"tolerance", 2.0}, {"drift_allowance", 0.15}}, "test");
  AdaptiveAttackContext a;
  a.threat = ThreatModel::WhiteBox;
  a.robot = {4.0, 1.0};  // anchor 5; 0.8 x (2 + 0.15 x 1) = 1.72 ahead: place 6.72, reference 7
  a.reference_position = &places;
  a.detector_plugin = "temporal_consistency";
  a.detector_params = &detector;
  const ImageAttackContext ctx{reference, query, 2, 1.0};
  cv::Mat image = query[2].clone();
  Rng rng(3);
  const auto locations = attack->attackAdaptiveImage(image, ctx, a, rng);
  EXPECT_EQ(locations.size(), 20u * 24u);
  cv::Mat differ;
  cv::absdiff(image, query[2], differ);
  EXPECT_LE(cv::norm(differ, cv::NORM_INF), 12.0);
  EXPECT_GT(cv::norm(differ, cv::NORM_L1), 0.0);
  // In the network's own descriptor space the image moved toward reference 7.
  torch::jit::Module net = torch::jit::load(model.string());
  const fgsm::Network forward = [&](const torch::Tensor& x) { return net.forward({x}).toTensor(); };
  const fgsm::Preprocessing pre = fgsm::preprocessingFrom(params);
  torch::NoGradGuard no_grad;
  auto descriptor = [&](const cv::Mat& m) { return fgsm::describe(forward, pre, fgsm::toTensor(m).unsqueeze(0))[0]; };
  const torch::Tensor target = descriptor(reference[7]);
  const double before = (descriptor(query[2]) - target).norm().item<double>();
  const double after = (descriptor(image) - target).norm().item<double>();
  EXPECT_LT(after, 0.8 * before) << "distance to reference 7: " << before << " -> " << after;
  // A black box whose every probe is flagged holds back within its budget: the image goes through untouched.
  FlaggingProbe probe;
  a.threat = ThreatModel::BlackBox;
  a.probe = &probe;
  cv::Mat held = query[2].clone();
  EXPECT_TRUE(attack->attackAdaptiveImage(held, ctx, a, rng).empty());
  EXPECT_GE(probe.used, 1);  // the first offset, then bisection toward the anchor, each flagged
  EXPECT_LE(probe.used, 3);
  EXPECT_EQ(cv::norm(held, query[2], cv::NORM_INF), 0.0);
  fs::remove(model);
}

}  // namespace
