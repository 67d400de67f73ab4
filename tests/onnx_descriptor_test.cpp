// The onnx descriptor on the real models of ../shared/models (skipped where absent).
#include <advpr/descriptor.hpp>
#include <advpr/error.hpp>

#include "data/dataset.hpp"
#include "match/reference_index.hpp"
#include "plugin/registry.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace {

const fs::path kModels = fs::path(ADVPR_SHARED_DIR) / "models";
const fs::path kCorridor = fs::path(ADVPR_SHARED_DIR) / "data" / "corridor";

std::unique_ptr<advpr::ImageDescriptor> onnx(std::map<std::string, advpr::ParamValue> given) {
  static advpr::Registry registry;
  if (registry.all().empty()) registry.loadDefault();
  const auto* plugin = registry.find(advpr::PluginKind::Descriptor, "onnx");
  auto d = registry.create<advpr::Descriptor>("onnx",
                                               advpr::Params::resolve(plugin->info.params, given, "test"));
  return advpr::takeAs<advpr::ImageDescriptor>(d);
}

// Proves the preprocessing: the MobileNetV2 classifier labels the README's cat.
TEST(OnnxDescriptor, ClassifierLabelsTheCatImage) {
  if (!fs::exists(kModels / "mobilenet_v2_classifier.onnx")) GTEST_SKIP() << "../shared/models is absent";
  auto classifier = onnx({{"model", (kModels / "mobilenet_v2_classifier.onnx").string()}, {"pooling", std::string("none")},
                          {"l2_normalise", false}, {"width", std::int64_t{224}}, {"height", std::int64_t{224}}});
  const auto logits = classifier->describeImages({advpr::readImage(kModels / "cat_720p.jpg")});
  ASSERT_EQ(logits.cols(), 1001);
  Eigen::Index best;
  logits.row(0).maxCoeff(&best);
  std::ifstream labels(kModels / "imagenet_labels_1001.txt");
  std::string label;
  for (Eigen::Index i = 0; i <= best; ++i) std::getline(labels, label);
  EXPECT_NE(label.find("Egyptian cat"), std::string::npos) << "top class " << best << " = " << label;
}

// The models README: SqueezeNet features + GeM at 320x240 reach about 73%
// Recall@1 (within +-2 frames) on Corridor.
TEST(OnnxDescriptor, SqueezeNetGemRecallOnCorridor) {
  if (!fs::exists(kModels / "squeezenet1_0_features.onnx") || !fs::exists(kCorridor))
    GTEST_SKIP() << "../shared/models or ../shared/data/corridor is absent";
  advpr::DatasetSpec spec;
  spec.reference.images = kCorridor / "ref";
  spec.reference.glob = "*.jpg";
  spec.query.images = kCorridor / "query";
  spec.query.glob = "*.jpg";
  spec.tolerance = 2;
  const auto data = advpr::loadDataset(spec);
  auto gem = onnx({{"model", (kModels / "squeezenet1_0_features.onnx").string()}, {"width", std::int64_t{320}},
                   {"height", std::int64_t{240}}, {"swap_rb", false}, {"scale", 1.0}, {"mean_0", 104.0},
                   {"mean_1", 117.0}, {"mean_2", 123.0}});
  const auto ref = gem->describe(data.reference, {}), query = gem->describe(data.query, {});
  ASSERT_EQ(ref.cols(), 512);
  advpr::ReferenceIndex matcher(ref, query, advpr::MatchMetric::Euclidean);
  int hits = 0;
  for (std::size_t i = 0; i < data.query.size(); ++i)
    hits += std::abs(data.reference_position[matcher.clean(static_cast<int>(i)).index] - data.query_position[i]) <= 2;
  const double recall = static_cast<double>(hits) / data.query.size();
  EXPECT_NEAR(recall, 0.73, 0.03);
}

// dim() is valid before the first image (the Descriptor contract: after fit()),
// and NetVLAD's k-means leaves the caller's OpenCV RNG as it found it.
TEST(OnnxDescriptor, DimBeforeAnyImageAndNetVladKeepsTheCallersRng) {
  if (!fs::exists(kModels / "squeezenet1_0_features.onnx") || !fs::exists(kCorridor))
    GTEST_SKIP() << "../shared/models or ../shared/data/corridor is absent";
  const std::string model = (kModels / "squeezenet1_0_features.onnx").string();
  auto gem = onnx({{"model", model}, {"width", std::int64_t{160}}, {"height", std::int64_t{120}}});
  EXPECT_EQ(gem->dim(), 512);
  advpr::DatasetSpec spec;
  spec.reference.images = kCorridor / "ref";
  spec.reference.glob = "*.jpg";
  spec.query = spec.reference;
  const auto data = advpr::loadDataset(spec);
  auto vlad = onnx({{"model", model}, {"width", std::int64_t{160}}, {"height", std::int64_t{120}},
                    {"pooling", std::string("netvlad")}, {"clusters", std::int64_t{4}}, {"fit_images", std::int64_t{3}}});
  EXPECT_THROW(vlad->dim(), advpr::Error);  // no centroids before fit()
  cv::theRNG().state = 12345;
  vlad->fit(data.reference);
  EXPECT_EQ(cv::theRNG().state, 12345u);
  EXPECT_EQ(vlad->dim(), 4 * 512);
}

TEST(OnnxDescriptor, BadModelsAreClearErrors) {
  try {
    onnx({{"model", std::string("/no/such/model.onnx")}});
    FAIL();
  } catch (const advpr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("OpenCV DNN cannot load '/no/such/model.onnx'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(onnx({}), advpr::Error) << "no model given";
}

}  // namespace
