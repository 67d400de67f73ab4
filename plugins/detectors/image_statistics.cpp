// A learned image-space detector: statistics of the query image that the
// paper's related work uses to spot manipulated images -- grey-level entropy,
// RMS contrast, GLCM contrast / homogeneity / energy (Haralick et al. 1973),
// Laplacian (sharpness) energy, mean gradient and the share of saturated
// pixels -- for the query and as differences to the matched reference image
// (the map's view of the same place), fed to an OpenCV ml classifier trained
// on clean and attacked calibration images (advpr train-detector).
#include <advpr/error.hpp>
#include <advpr/learned_detector.hpp>

#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>

namespace advpr {
namespace {

constexpr int kStats = 8;

std::array<float, kStats> imageStatistics(const cv::Mat& image) {
  cv::Mat grey;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4) cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  else grey = image;
  if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);
  std::array<double, 256> hist{};
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) hist[grey.at<uchar>(y, x)] += 1;
  const double n = static_cast<double>(grey.total());
  double entropy = 0;
  for (double c : hist)
    if (c > 0) entropy -= c / n * std::log2(c / n);
  cv::Scalar mean, sd;
  cv::meanStdDev(grey, mean, sd);
  // GLCM at 16 grey levels, offsets (0,1) and (1,0), symmetric, normalised.
  constexpr int L = 16;
  double glcm[L][L] = {};
  double pairs = 0;
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) {
      const int a = grey.at<uchar>(y, x) * L / 256;
      if (x + 1 < grey.cols) {
        const int b = grey.at<uchar>(y, x + 1) * L / 256;
        glcm[a][b] += 1, glcm[b][a] += 1, pairs += 2;
      }
      if (y + 1 < grey.rows) {
        const int b = grey.at<uchar>(y + 1, x) * L / 256;
        glcm[a][b] += 1, glcm[b][a] += 1, pairs += 2;
      }
    }
  double contrast = 0, homogeneity = 0, energy = 0;
  for (int i = 0; i < L; ++i)
    for (int j = 0; j < L; ++j) {
      const double p = pairs > 0 ? glcm[i][j] / pairs : 0;
      contrast += p * (i - j) * (i - j);
      homogeneity += p / (1.0 + std::abs(i - j));
      energy += p * p;
    }
  cv::Mat lap, gx, gy, mag;
  cv::Laplacian(grey, lap, CV_32F);
  cv::Scalar lap_mean, lap_sd;
  cv::meanStdDev(lap, lap_mean, lap_sd);
  cv::Sobel(grey, gx, CV_32F, 1, 0);
  cv::Sobel(grey, gy, CV_32F, 0, 1);
  cv::magnitude(gx, gy, mag);
  const double saturated = (hist[0] + hist[255]) / n;
  return {static_cast<float>(entropy / 8.0),
          static_cast<float>(sd[0] / 255.0),
          static_cast<float>(contrast / ((L - 1) * (L - 1))),
          static_cast<float>(homogeneity),
          static_cast<float>(std::sqrt(energy)),
          static_cast<float>(std::log1p(lap_sd[0])),
          static_cast<float>(cv::mean(mag)[0] / 255.0),
          static_cast<float>(saturated)};
}

class ImageStatistics : public ClonableDetector<ImageStatistics, LearnedDetector> {
 public:
  explicit ImageStatistics(const Params& p) : ClonableDetector(p) {}
  bool needsImages() const override { return true; }
  bool needsDistances() const override { return false; }

  std::vector<std::string> featureNames() const override {
    const char* base[kStats] = {"entropy", "rms_contrast", "glcm_contrast", "glcm_homogeneity",
                                "glcm_energy", "laplacian", "gradient", "saturated"};
    std::vector<std::string> names;
    for (const char* b : base) names.push_back(b);
    for (const char* b : base) names.push_back(std::string(b) + "_minus_matched_reference");
    return names;
  }

  void fitFeatures(const DetectorSetup& setup) override {
    if (!setup.reference_images)
      fail("image_statistics looks at images: it needs attacks.space: image (reference images for '{}')",
           setup.descriptor);
    auto stats = std::make_shared<std::vector<std::array<float, kStats>>>();
    for (const auto& image : *setup.reference_images) stats->push_back(imageStatistics(image));
    reference_ = std::move(stats);
  }

  std::vector<float> features(const DetectionInput& in) const override {
    if (!in.image) fail("image_statistics needs the query image (attacks.space: image)");
    if (!reference_) fail("image_statistics was not fitted on the reference images");
    const auto q = imageStatistics(*in.image);
    const auto& r = reference_->at(in.matched_reference);
    std::vector<float> out(q.begin(), q.end());
    for (int k = 0; k < kStats; ++k) out.push_back(q[k] - r[k]);
    return out;
  }

 private:
  std::shared_ptr<const std::vector<std::array<float, kStats>>> reference_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::ImageStatistics>("image_statistics",
      "learned image-space detector: entropy, contrast, GLCM and sharpness statistics -> OpenCV ml classifier",
      advpr::learnedDetectorParams());
}
