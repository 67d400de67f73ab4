// FGSM/PGD maths (plugins/attacks/fgsm_core.hpp) on a small smooth network,
// and the fgsm plugin on the real SqueezeNet TorchScript model.
#include <advpr/attack.hpp>
#include <advpr/descriptor.hpp>

#include "../plugins/attacks/fgsm_core.hpp"
#include "conformance/conformance.hpp"
#include "small_torch_network.hpp"
#include "plugin/registry.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

namespace {

using namespace advpr;

struct SmallNet {
  torch::nn::Sequential seq;
  SmallNet() {
    torch::manual_seed(7);
    seq = torch::nn::Sequential(torch::nn::Conv2d(torch::nn::Conv2dOptions(3, 8, 3).padding(1)), torch::nn::Tanh(),
                                torch::nn::Conv2d(torch::nn::Conv2dOptions(8, 6, 3).padding(1)), torch::nn::Sigmoid());
    seq->to(torch::kDouble);
  }
  fgsm::Network network() {
    return [this](const torch::Tensor& x) { return seq->forward(x.to(torch::kDouble)); };
  }
};

struct TripletSetup {
  SmallNet net;
  fgsm::Preprocessing pre;
  torch::Tensor pixels, positive, negative;
  TripletSetup() {
    pre.width = 12;
    pre.height = 10;
    torch::manual_seed(3);
    pixels = 60 + 120 * torch::rand({10, 12, 3}, torch::kDouble);  // away from 0 and 255: no clipping
    torch::NoGradGuard no_grad;
    positive = fgsm::describe(net.network(), pre, pixels + 5);
    negative = fgsm::describe(net.network(), pre, 255 - pixels);
  }
  torch::Tensor loss(const torch::Tensor& x) {
    return fgsm::lossOf(net.network(), pre, x, positive, negative, 2.0);
  }
};

TEST(Fgsm, GradientMatchesFiniteDifferences) {
  TripletSetup s;
  const auto grad = fgsm::gradient(s.net.network(), s.pre, s.pixels, s.positive, s.negative, 2.0);
  torch::manual_seed(11);
  for (int k = 0; k < 3; ++k) {
    const auto direction = torch::randn_like(s.pixels);
    const double h = 1e-3;
    torch::NoGradGuard no_grad;
    const double numeric = (s.loss(s.pixels + h * direction) - s.loss(s.pixels - h * direction)).item<double>() / (2 * h);
    const double analytic = (grad * direction).sum().item<double>();
    EXPECT_NEAR(analytic, numeric, 1e-6 + 1e-4 * std::abs(numeric));
  }
}

TEST(Fgsm, ZeroEpsilonLeavesTheImageUnchanged) {
  TripletSetup s;
  const auto mask = torch::ones({10, 12, 1}, torch::kDouble);
  const auto out = fgsm::attack(s.net.network(), s.pre, s.pixels, s.positive, s.negative, 2.0, 0.0, 1, 1.0, mask);
  EXPECT_TRUE(torch::equal(out, s.pixels));
}

TEST(Fgsm, PerturbationHasLInfinityNormEpsilonAndRaisesTheLoss) {
  TripletSetup s;
  const auto mask = torch::ones({10, 12, 1}, torch::kDouble);
  for (double eps : {1.0, 4.0, 8.0}) {
    const auto out = fgsm::attack(s.net.network(), s.pre, s.pixels, s.positive, s.negative, 2.0, eps, 1, 1.0, mask);
    EXPECT_NEAR((out - s.pixels).abs().max().item<double>(), eps, 1e-9);
    torch::NoGradGuard no_grad;
    EXPECT_GT(s.loss(out).item<double>(), s.loss(s.pixels).item<double>()) << "epsilon " << eps;
  }
  // PGD stays inside the epsilon ball and raises the loss at least as much as one step here.
  const auto pgd = fgsm::attack(s.net.network(), s.pre, s.pixels, s.positive, s.negative, 2.0, 4.0, 10, 1.0, mask);
  EXPECT_LE((pgd - s.pixels).abs().max().item<double>(), 4.0 + 1e-9);
  torch::NoGradGuard no_grad;
  EXPECT_GT(s.loss(pgd).item<double>(), s.loss(s.pixels).item<double>());
}

TEST(Fgsm, PoolingNoneAttacksNetworksThatOutputDescriptors) {
  // A network with its own pooling (as tools/export --torchscript writes): 1 x D out.
  SmallNet inner;
  const fgsm::Network net = [&inner](const torch::Tensor& x) { return inner.network()(x).flatten(1); };
  fgsm::Preprocessing pre;
  pre.width = 12;
  pre.height = 10;
  pre.pooling = "none";
  torch::manual_seed(3);
  const auto pixels = 60 + 120 * torch::rand({10, 12, 3}, torch::kDouble);
  torch::Tensor positive, negative;
  {
    torch::NoGradGuard no_grad;
    positive = fgsm::describe(net, pre, pixels + 5);
    negative = fgsm::describe(net, pre, 255 - pixels);
  }
  EXPECT_EQ(positive.size(1), 6 * 10 * 12);
  EXPECT_NEAR(positive.norm().item<double>(), 1.0, 1e-9);
  const auto mask = torch::ones({10, 12, 1}, torch::kDouble);
  const auto out = fgsm::attack(net, pre, pixels, positive, negative, 2.0, 4.0, 1, 1.0, mask);
  torch::NoGradGuard no_grad;
  EXPECT_GT(fgsm::lossOf(net, pre, out, positive, negative, 2.0).item<double>(),
            fgsm::lossOf(net, pre, pixels, positive, negative, 2.0).item<double>());
  // GeM pooling of a 1 x D output is a clear error that names the fix.
  pre.pooling = "gem";
  try {
    fgsm::describe(net, pre, pixels);
    FAIL() << "gem pooling of a 2-D output was accepted";
  } catch (const advpr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("set pooling: none"), std::string::npos) << e.what();
  }
}

TEST(Fgsm, MaskConfinesThePerturbation) {
  TripletSetup s;
  auto mask = torch::zeros({10, 12, 1}, torch::kDouble);
  mask.index_put_({torch::indexing::Slice(2, 5), torch::indexing::Slice(3, 7)}, 1.0);
  const auto out = fgsm::attack(s.net.network(), s.pre, s.pixels, s.positive, s.negative, 2.0, 6.0, 1, 1.0, mask);
  const auto changed = ((out - s.pixels).abs().sum(2) > 0).to(torch::kDouble);
  EXPECT_TRUE(torch::equal(changed * (1 - mask.squeeze(2)), torch::zeros_like(changed)));
}

TEST(FgsmPlugin, AttacksARealImageWithinEpsilonInBothModes) {
  namespace fs = std::filesystem;
  const fs::path model = fs::path(ADVPR_SHARED_DIR) / "models" / "squeezenet1_0_features.ts.pt";
  const fs::path corridor = fs::path(ADVPR_SHARED_DIR) / "data" / "corridor";
  if (!fs::exists(model) || !fs::exists(corridor)) GTEST_SKIP() << "../shared models or corridor data are absent";
  Registry registry;
  registry.loadDefault();
  const auto* plugin = registry.find(PluginKind::Attack, "fgsm");
  ASSERT_NE(plugin, nullptr) << "built with LibTorch, the fgsm plugin must be present";
  std::vector<cv::Mat> reference, query;
  for (int i = 0; i < 111; i += 3) {
    reference.push_back(readImage(corridor / "ref" / fmt::format("{:07d}.jpg", i)));
    query.push_back(readImage(corridor / "query" / fmt::format("{:07d}.jpg", i)));
  }
  // Both sample modes: the true match as positive, and the network's own estimate (no ground truth).
  for (const char* mode : {"ground_truth", "estimate"}) {
    auto attack = registry.create<Attack>("fgsm", Params::resolve(plugin->info.params,
        {{"model", model.string()}, {"width", std::int64_t{320}}, {"height", std::int64_t{240}}, {"swap_rb", false},
         {"scale", 1.0}, {"mean_0", 104.0}, {"mean_1", 117.0}, {"mean_2", 123.0}, {"epsilon", 8.0},
         {"placement", std::string("noise")}, {"mode", std::string(mode)}}, "test"));
    EXPECT_EQ(attack->usesGroundTruth(), std::string(mode) == "ground_truth");
    cv::Mat image = query[10].clone();
    ImageAttackContext ctx{reference, query, 10, 1.0};
    if (attack->usesGroundTruth()) ctx.true_reference = 10;
    Rng rng(1);
    const auto locations = attack->attackImage(image, ctx, rng);
    EXPECT_EQ(locations.size(), static_cast<std::size_t>(image.rows * image.cols)) << mode;
    EXPECT_LE(cv::norm(image, query[10], cv::NORM_INF), 8.0) << mode;
    EXPECT_GT(cv::norm(image, query[10], cv::NORM_L1), 0.0) << mode;
  }
}

// A small TorchScript network written to `path` (Module::define compiles
// TorchScript source), so the plugin's batching is tested without ../shared.
// 1x1 convolutions through oneDNN (pointwiseConvolutionThroughOneDnn) give
// LibTorch's own values and input gradients: both kinds of node a graph has
// (aten::conv2d as scripted, aten::_convolution as traced), with and without
// a bias, rewritten; a strided 1x1 and a 3x3 left alone; at one thread (where
// LibTorch runs its THNN fallback) and two, in both layouts.
TEST(PointwiseConvolution, GivesLibTorchsValuesAndInputGradients) {
  torch::manual_seed(13);
  torch::jit::Module m("Pointwise");
  m.register_parameter("w1", torch::randn({16, 3, 1, 1}), false);
  m.register_parameter("b1", torch::randn({16}), false);
  m.register_parameter("w2", torch::randn({8, 16, 3, 3}) * 0.2, false);
  m.register_parameter("w3", torch::randn({12, 8, 1, 1}) * 0.3, false);
  m.register_parameter("w4", torch::randn({5, 12, 1, 1}) * 0.3, false);
  m.define(R"(
def forward(self, x):
    y = torch.tanh(torch.conv2d(x, self.w1, self.b1, [1, 1], [0, 0]))
    y = torch.tanh(torch.conv2d(y, self.w2, None, [1, 1], [1, 1]))
    y = torch.tanh(torch._convolution(y, self.w3, None, [1, 1], [0, 0], [1, 1], False, [0, 0], 1, False, False, True, True))
    return torch.conv2d(y, self.w4, None, [2, 2], [0, 0])
)");
  m.eval();
  auto reference = torch::jit::freeze(m.clone());
  auto rewritten = torch::jit::freeze(m.clone());
  auto graph = torch::jit::toGraphFunction(rewritten.get_method("forward").function()).graph();
  EXPECT_EQ(torch_network::pointwiseConvolutionThroughOneDnn(*graph), 2);
  const int threads_before = torch::get_num_threads();
  for (const int threads : {1, 2})
    for (const auto layout : {at::MemoryFormat::Contiguous, at::MemoryFormat::ChannelsLast}) {
      torch::set_num_threads(threads);
      const auto x0 = torch::randn({2, 3, 17, 19}).contiguous(layout);
      const auto run = [&](torch::jit::Module& net) {
        const auto x = x0.clone().requires_grad_(true);
        const auto out = net.forward({x}).toTensor();
        const auto grad = torch::autograd::grad({(out * out).sum()}, {x})[0];
        return std::make_pair(out.detach(), grad);
      };
      const auto [want_out, want_grad] = run(reference);
      const auto [out, grad] = run(rewritten);
      const std::string what = fmt::format("{} thread(s), {}", threads, layout == at::MemoryFormat::Contiguous ? "contiguous" : "channels_last");
      ASSERT_EQ(out.sizes(), want_out.sizes()) << what;
      EXPECT_LT((out - want_out).abs().max().item<float>(), 1e-4f * want_out.abs().max().item<float>()) << what;
      EXPECT_LT((grad - want_grad).abs().max().item<float>(), 1e-4f * want_grad.abs().max().item<float>()) << what;
      EXPECT_GT(want_grad.abs().max().item<float>(), 0.0f) << what;
    }
  torch::set_num_threads(threads_before);
}

// ReLU6's clamp becomes hardtanh (clampAsHardtanh), inside a loop's block
// too, with the same values; a one-sided clamp (GeM's clamp_min) stays.
TEST(ClampAsHardtanh, RewritesTwoSidedClampsOnly) {
  torch::jit::Module m("Clamps");
  m.define(R"(
def forward(self, x):
    y = torch.clamp(x, 0.0, 6.0)
    for _ in range(2):
        y = torch.clamp(y * 2.0, 0.0, 6.0)
    return torch.clamp(y, 0.5, None)
)");
  m.eval();
  auto rewritten = m.clone();
  torch_network::clampAsHardtanh(rewritten);
  auto graph = torch::jit::toGraphFunction(rewritten.get_method("forward").function()).graph();
  const auto count = [&](const char* kind) {
    return torch::jit::findAllNodes(*graph, c10::Symbol::fromQualString(kind), /*recurse=*/true).size();
  };
  EXPECT_EQ(count("aten::hardtanh"), 2u);
  EXPECT_EQ(count("aten::clamp"), 1u);
  const auto x = torch::linspace(-3, 9, 25);
  EXPECT_TRUE(torch::equal(rewritten.forward({x}).toTensor(), m.forward({x}).toTensor()));
}

// Images attacked in batches (attackImages, batch > 1) against the same
// images one at a time: the same locations and random streams, and pixels
// equal up to the rounding of batched convolutions -- stated tolerance: at
// least 99% of the values identical, none further apart than 2 epsilon (a
// gradient component whose sign flips), for FGSM and PGD, both layouts and
// both positive modes.
TEST(FgsmPlugin, BatchesGiveWhatOneImageAtATimeGives) {
  namespace fs = std::filesystem;
  const fs::path model = fs::temp_directory_path() / fmt::format("advpr-fgsm-small-{}.pt", ::getpid());
  saveSmallNetwork(model);
  Registry registry;
  registry.loadDefault();
  const auto* plugin = registry.find(PluginKind::Attack, "fgsm");
  ASSERT_NE(plugin, nullptr);
  std::vector<cv::Mat> reference, query;
  for (int r = 0; r < 12; ++r) reference.push_back(conformance::randomImage(20, 24, 100 + r));
  for (int i = 0; i < 7; ++i) query.push_back(conformance::randomImage(20, 24, 1 + i));
  for (const char* mode : {"ground_truth", "estimate"})
    for (const char* layout : {"contiguous", "channels_last"})
      for (const std::int64_t steps : {1, 3}) {
        const auto make = [&](std::int64_t batch) {
          return registry.create<Attack>("fgsm", Params::resolve(plugin->info.params,
              {{"model", model.string()}, {"width", std::int64_t{24}}, {"height", std::int64_t{20}},
               {"scale", 1.0 / 255}, {"pooling", std::string("gem")}, {"epsilon", 6.0}, {"alpha", 2.0},
               {"steps", steps}, {"negative_gap", std::int64_t{1}}, {"mode", std::string(mode)},
               {"memory_format", std::string(layout)}, {"batch", batch}}, "test"));
        };
        const auto single = make(1), batched = make(4);
        EXPECT_EQ(batched->imageBatchSize(), 4);
        std::vector<cv::Mat> one, many;
        std::vector<ImageAttackContext> contexts;
        std::vector<Rng> rng_one, rng_many;
        for (int i = 0; i < 4; ++i) {
          contexts.push_back({reference, query, i, 0.6});
          contexts.back().true_reference = 2 * i;
          one.push_back(query[i].clone());
          many.push_back(query[i].clone());
          rng_one.emplace_back(Rng::forEvent(9, 0, 0, i));
          rng_many.emplace_back(Rng::forEvent(9, 0, 0, i));
        }
        std::vector<std::vector<int>> locations_one;
        for (int i = 0; i < 4; ++i) locations_one.push_back(single->attackImage(one[i], contexts[i], rng_one[i]));
        const auto locations_many = batched->attackImages(many, contexts, rng_many);
        const std::string what = fmt::format("{} {} steps {}", mode, layout, steps);
        ASSERT_EQ(locations_many.size(), 4u) << what;
        for (int i = 0; i < 4; ++i) {
          EXPECT_EQ(locations_many[i], locations_one[i]) << what << " image " << i;
          EXPECT_EQ(rng_many[i](), rng_one[i]()) << what << " image " << i;
          cv::Mat differ;
          cv::absdiff(many[i], one[i], differ);
          EXPECT_LE(cv::norm(differ, cv::NORM_INF), 12.0) << what << " image " << i;
          EXPECT_LE(cv::countNonZero(differ.reshape(1)), static_cast<int>(differ.total() * 3 / 100)) << what << " image " << i;
          EXPECT_GT(cv::norm(many[i], query[i], cv::NORM_L1), 0.0) << what << " image " << i;
        }
      }
  fs::remove(model);
}

}  // namespace

namespace {

// Parity of the two engines on the same network: the torchscript descriptor
// (LibTorch) and the onnx descriptor (OpenCV DNN) on SqueezeNet, GeM-pooled,
// on Corridor images at their own size (no resize, so only the convolutions'
// arithmetic may differ), in batches and before any image (dim()).
TEST(TorchScriptDescriptor, MatchesTheOnnxEngineOnSqueezeNet) {
  namespace fs = std::filesystem;
  const fs::path models = fs::path(ADVPR_SHARED_DIR) / "models";
  const fs::path corridor = fs::path(ADVPR_SHARED_DIR) / "data" / "corridor";
  if (!fs::exists(models / "squeezenet1_0_features.ts.pt") || !fs::exists(corridor))
    GTEST_SKIP() << "../shared models or corridor data are absent";
  Registry registry;
  registry.loadDefault();
  const std::map<std::string, ParamValue> common{{"width", std::int64_t{160}}, {"height", std::int64_t{120}},
                                                 {"swap_rb", false}, {"scale", 1.0}, {"mean_0", 104.0},
                                                 {"mean_1", 117.0}, {"mean_2", 123.0}, {"batch", std::int64_t{4}}};
  auto make = [&](const char* plugin, const fs::path& model) {
    const auto* info = registry.find(PluginKind::Descriptor, plugin);
    EXPECT_NE(info, nullptr) << plugin;
    auto given = common;
    given["model"] = model.string();
    auto base = registry.create<Descriptor>(plugin, Params::resolve(info->info.params, given, "test"));
    return takeAs<ImageDescriptor>(base);
  };
  const auto torch_engine = make("torchscript", models / "squeezenet1_0_features.ts.pt");
  const auto onnx_engine = make("onnx", models / "squeezenet1_0_features.onnx");
  ASSERT_TRUE(torch_engine && onnx_engine);
  EXPECT_EQ(torch_engine->dim(), 512);
  std::vector<cv::Mat> images;
  for (int i = 0; i < 111; i += 11) images.push_back(readImage(corridor / "query" / fmt::format("{:07d}.jpg", i)));
  const FeatureMatrix a = torch_engine->describeImages(images), b = onnx_engine->describeImages(images);
  ASSERT_EQ(a.rows(), static_cast<Eigen::Index>(images.size()));
  ASSERT_EQ(a.cols(), b.cols());
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-4f);
  // Batches change nothing: each image alone gives its row.
  for (std::size_t i = 0; i < images.size(); i += 5)
    EXPECT_LT((torch_engine->describeImages({images[i]}).row(0) - a.row(static_cast<Eigen::Index>(i))).cwiseAbs().maxCoeff(), 1e-5f);
}

}  // namespace
