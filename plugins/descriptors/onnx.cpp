// Any ONNX network through OpenCV DNN as a VPR descriptor: preprocessing
// (size, colour order, scale, mean, std) and the pooling of its feature map
// (none, mean, max, GeM, NetVLAD) are parameters, so ImageNet backbones
// become place descriptors and exported VPR models run as they are.
#include <advpr/descriptor.hpp>
#include <advpr/error.hpp>
#include <advpr/feature_io.hpp>
#include <advpr/preprocessing.hpp>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include <cmath>
#include <mutex>

namespace advpr {
namespace {

// The pooling parameter, parsed once (the choice list of its ParamSpec is the same set).
enum class Pooling { None, Mean, Max, Gem, NetVlad };
Pooling parsePooling(const std::string& name) {
  if (name == "none") return Pooling::None;
  if (name == "mean") return Pooling::Mean;
  if (name == "max") return Pooling::Max;
  if (name == "gem") return Pooling::Gem;
  if (name == "netvlad") return Pooling::NetVlad;
  advpr::fail("onnx: pooling '{}' is not one of: none, mean, max, gem, netvlad", name);
}

class OnnxDescriptor : public NetworkDescriptor {
 public:
  explicit OnnxDescriptor(const Params& p)
      : NetworkDescriptor(p),
        model_(p.getString("model")),
        output_(p.getString("output")),
        pre_(ImagePreprocessing::fromParams(p)),
        pooling_(parsePooling(p.getString("pooling"))),
        gem_p_(p.getDouble("gem_p")),
        l2_(p.getBool("l2_normalise")),
        clusters_(p.get<int>("clusters")),
        alpha_(p.getDouble("netvlad_alpha")),
        fit_images_(p.get<int>("fit_images")) {
    batch_size_ = p.get<int>("batch");
    if (model_.empty()) fail("onnx: parameter 'model' must name an .onnx file");
    try {
      net_ = cv::dnn::readNetFromONNX(model_);
    } catch (const cv::Exception& e) {
      fail("onnx: OpenCV DNN cannot load '{}': {}. Export the model with tools/export (graphs OpenCV 4.6 "
           "accepts) or check the file",
           model_, e.what());
    }
    if (net_.empty()) fail("onnx: '{}' loaded as an empty network", model_);
    net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    const std::string centroids = p.getString("centroids");
    if (!centroids.empty()) setCentroids(readNpy(centroids), centroids);
  }

  bool fitsOnReference() const override { return pooling_ == Pooling::NetVlad && centroids_.rows() == 0; }

  void fit(const Traverse& reference) override {
    if (pooling_ != Pooling::NetVlad || centroids_.rows() > 0) return;
    // NetVLAD's own initialisation: k-means of local features of reference images.
    const std::size_t n = reference.images.size();
    const std::size_t step = std::max<std::size_t>(1, n / std::max(1, fit_images_));
    cv::Mat samples;
    for (std::size_t i = 0; i < n; i += step) {
      cv::Mat map = forward({readImage(reference.images[i])});
      const int channels = map.size[1], cells = map.size[2] * map.size[3];
      cv::Mat local(channels, cells, CV_32F, map.ptr<float>(0));
      cv::Mat rows = local.t();
      for (int r = 0; r < rows.rows; ++r) cv::normalize(rows.row(r), rows.row(r));
      samples.push_back(rows);
    }
    if (samples.rows < clusters_)
      fail("onnx: NetVLAD needs at least {} local features to cluster, the reference gave {}", clusters_, samples.rows);
    // Deterministic k-means++ seeding, without changing the caller's OpenCV RNG.
    const auto caller_rng = cv::theRNG().state;
    cv::theRNG().state = 0x5EED;
    cv::Mat labels, centres;
    cv::kmeans(samples, clusters_, labels, cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-4),
               3, cv::KMEANS_PP_CENTERS, centres);
    cv::theRNG().state = caller_rng;
    FeatureMatrix c(centres.rows, centres.cols);
    for (int r = 0; r < centres.rows; ++r)
      for (int k = 0; k < centres.cols; ++k) c(r, k) = centres.at<float>(r, k);
    setCentroids(c, "k-means of the reference");
  }

  std::string dimUnknownBecause() const override {
    return fitsOnReference() ? "onnx: NetVLAD's dimension is known after fit() clusters its centroids" : "";
  }

  FeatureMatrix describeImages(const std::vector<cv::Mat>& images) const override {
    const cv::Mat maps = forward(images);
    const int channels = maps.size[1], cells = maps.dims == 4 ? maps.size[2] * maps.size[3] : 1;
    FeatureMatrix out;
    for (int b = 0; b < maps.size[0]; ++b) {
      Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> map(
          maps.ptr<float>(b), channels, cells);
      FeatureRow v = pool(map);
      if (l2_ && v.norm() > 0) v.normalize();
      if (out.size() == 0) out.resize(maps.size[0], v.size());
      out.row(b) = v;
    }
    return remember(std::move(out));
  }

 private:
  void setCentroids(const FeatureMatrix& c, const std::string& origin) {
    centroids_ = c;
    centroids_.rowwise().normalize();
    if (!centroids_.allFinite()) fail("onnx: NetVLAD centroids from {} contain NaN/Inf", origin);
  }

  cv::Mat forward(const std::vector<cv::Mat>& images) const {
    cv::Mat blob = cv::dnn::blobFromImages(images, pre_.scale, cv::Size(pre_.width, pre_.height),
                                           cv::Scalar(pre_.mean[0], pre_.mean[1], pre_.mean[2]), pre_.swap_rb, false,
                                           CV_32F);
    for (int c = 0; c < 3 && blob.size[1] == 3; ++c)
      if (pre_.std[c] != 1.0)
        for (int b = 0; b < blob.size[0]; ++b) {
          cv::Mat plane(blob.size[2], blob.size[3], CV_32F, blob.ptr<float>(b, c));
          plane /= pre_.std[c];
        }
    std::lock_guard<std::mutex> lock(networkMutex());
    cv::Mat out;
    try {
      net_.setInput(blob);
      out = output_.empty() ? net_.forward() : net_.forward(output_);
    } catch (const cv::Exception& e) {
      fail("onnx: '{}' failed on {} {}x{} image(s): {}{}", model_, images.size(), pre_.width, pre_.height, e.what(),
           images.size() > 1 ? " -- if the graph has a fixed batch of 1 (tools/export graphs do), set batch: 1" : "");
    }
    if (out.dims >= 2 && out.size[0] != static_cast<int>(images.size()))
      fail("onnx: '{}' returned {} output(s) for a batch of {} images: the graph has a fixed batch size; set batch: {}",
           model_, out.size[0], images.size(), out.size[0]);
    if (out.dims != 4 && out.dims != 2)
      fail("onnx: '{}' output '{}' has {} dimensions; expected N x C x H x W (or N x D with pooling: none)", model_,
           output_.empty() ? "default" : output_, out.dims);
    if (out.dims == 2 && pooling_ != Pooling::None)
      fail("onnx: '{}' gives N x D vectors: set pooling: none", model_);
    return out.clone();
  }

  template <typename Map>
  FeatureRow pool(const Map& map) const {
    const Eigen::Index channels = map.rows();
    FeatureRow v;
    if (pooling_ == Pooling::None) {
      v = Eigen::Map<const FeatureRow>(map.data(), map.size());
    } else if (pooling_ == Pooling::Mean) {
      v = map.rowwise().mean().transpose();
    } else if (pooling_ == Pooling::Max) {
      v = map.rowwise().maxCoeff().transpose();
    } else if (pooling_ == Pooling::Gem) {
      v.resize(channels);
      for (Eigen::Index c = 0; c < channels; ++c)
        v[c] = static_cast<float>(std::pow(map.row(c).array().max(1e-6f).pow(static_cast<float>(gem_p_)).mean(), 1.0 / gem_p_));
    } else {
      v = netvlad(map);
    }
    return v;
  }

  template <typename Map>
  FeatureRow netvlad(const Map& map) const {
    if (centroids_.rows() == 0) fail("onnx: NetVLAD pooling has no centroids (give 'centroids' or let fit() cluster)");
    if (centroids_.cols() != map.rows())
      fail("onnx: NetVLAD centroids have {} dimensions, the feature map {} channels", centroids_.cols(), map.rows());
    const Eigen::Index k_count = centroids_.rows(), channels = map.rows();
    FeatureMatrix vlad = FeatureMatrix::Zero(k_count, channels);
    Eigen::VectorXf logits(k_count);
    for (Eigen::Index i = 0; i < map.cols(); ++i) {
      Eigen::VectorXf x = map.col(i);
      if (x.norm() > 0) x.normalize();
      for (Eigen::Index k = 0; k < k_count; ++k) logits[k] = -static_cast<float>(alpha_) * (x.transpose() - centroids_.row(k)).squaredNorm();
      const float top = logits.maxCoeff();
      Eigen::VectorXf a = (logits.array() - top).exp();
      a /= a.sum();
      for (Eigen::Index k = 0; k < k_count; ++k) vlad.row(k) += a[k] * (x.transpose() - centroids_.row(k));
    }
    for (Eigen::Index k = 0; k < k_count; ++k)
      if (vlad.row(k).norm() > 0) vlad.row(k).normalize();  // intra-normalisation
    return Eigen::Map<const FeatureRow>(vlad.data(), vlad.size());
  }

  std::string model_, output_;
  ImagePreprocessing pre_;
  Pooling pooling_;
  double gem_p_;
  bool l2_;
  int clusters_;
  double alpha_;
  int fit_images_;
  FeatureMatrix centroids_;
  mutable cv::dnn::Net net_;
};

}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  using namespace advpr;
  auto info = pluginInfo<OnnxDescriptor>("onnx",
      "an ONNX network run by OpenCV DNN, its feature map pooled (none, mean, max, GeM, NetVLAD) and L2-normalised",
      [] {
        std::vector<ParamSpec> specs{pathParam("model", "", "the .onnx file"),
                                     stringParam("output", "", {}, "output layer name; empty = the network's output")};
        for (auto& spec : imagePreprocessingParams()) specs.push_back(std::move(spec));
        for (auto& spec : std::vector<ParamSpec>{
       stringParam("pooling", "gem", {"none", "mean", "max", "gem", "netvlad"}, "pooling of the C x H x W output"),
       doubleParam("gem_p", 3.0, 0.1, 100.0, "GeM exponent"),
       boolParam("l2_normalise", true, "L2-normalise the descriptor"),
       pathParam("centroids", "", "NetVLAD centroids (.npy, K x C); empty = k-means on the reference"),
       intParam("clusters", 16, 2, 1024, "NetVLAD clusters when centroids are learnt"),
       doubleParam("netvlad_alpha", 100.0, 0.0, 1e6, "NetVLAD soft-assignment sharpness"),
       intParam("fit_images", 200, 1, 1000000, "reference images sampled for k-means"),
       intParam("batch", 1, 1, 4096,
                "images per forward pass (1: fastest for every model measured on CPU, docs/performance.md; "
                "exported graphs need 1)")})
          specs.push_back(std::move(spec));
        return specs;
      }());
  // For the conformance suite: a real model where ../shared/models exists.
  info.example = {{"model", std::string("${ADVPR_MODELS:-../shared/models}/squeezenet1_0_features.onnx")},
                  {"swap_rb", false}, {"scale", 1.0}, {"mean_0", 104.0}, {"mean_1", 117.0}, {"mean_2", 123.0},
                  {"width", std::int64_t{64}}, {"height", std::int64_t{48}}};
  registrar.add(std::move(info));
}
