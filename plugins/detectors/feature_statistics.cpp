// A real detector from the descriptor alone: how far the query's values lie
// outside the distribution of the reference descriptors (the map). Feature-
// space attacks write values the map never holds (flat, random), or move the
// query off the manifold the reference spans.
//   zscore:      share of dimensions whose |z| (per-dimension mean/std over
//                the reference) exceeds `z`.
//   mahalanobis: squared Mahalanobis distance in the reference's leading
//                `components` PCA directions plus the normalised residual
//                outside them, per degree of freedom.
// The flag threshold is set on the map itself: the score that only
// `reference_fpr` of the reference frames exceed (no attacked data needed).
#include <advpr/detector.hpp>
#include <advpr/error.hpp>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

namespace advpr {
namespace {
class FeatureStatistics : public ClonableDetector<FeatureStatistics> {
 public:
  explicit FeatureStatistics(const Params& p)
      : mahalanobis_(p.getString("statistic") == "mahalanobis"), z_(p.getDouble("z")),
        components_(p.get<int>("components")), reference_fpr_(p.getDouble("reference_fpr")) {}
  bool needsDistances() const override { return false; }

  void fit(const DetectorSetup& setup) override {
    const FeatureMatrix& ref = *setup.reference;
    if (ref.rows() < 3) fail("feature_statistics needs at least 3 reference frames, got {}", ref.rows());
    mean_ = ref.colwise().mean();
    sd_ = ((ref.rowwise() - mean_).array().square().colwise().mean()).sqrt().matrix();
    for (Eigen::Index d = 0; d < sd_.size(); ++d) sd_[d] = std::max(sd_[d], 1e-6f);
    if (mahalanobis_) {
      const int k = std::min<int>(components_, static_cast<int>(std::min(ref.rows() - 1, ref.cols())));
      cv::Mat data(static_cast<int>(ref.rows()), static_cast<int>(ref.cols()), CV_32F,
                   const_cast<float*>(ref.data()));
      pca_ = std::make_shared<cv::PCA>(data, cv::noArray(), cv::PCA::DATA_AS_ROW, k);
      residual_scale_ = 1.0;
      double sum = 0;
      for (int r = 0; r < data.rows; ++r) sum += residual(data.row(r));
      residual_scale_ = std::max(sum / data.rows, 1e-12);
    }
    std::vector<double> scores;
    for (Eigen::Index r = 0; r < ref.rows(); ++r) scores.push_back(score(ref.row(r).data(), static_cast<int>(ref.cols())));
    std::sort(scores.begin(), scores.end());
    const auto at = static_cast<std::size_t>(std::floor((1.0 - reference_fpr_) * (scores.size() - 1)));
    threshold_ = scores[std::min(at, scores.size() - 1)];
  }

  DetectionReport detect(const DetectionInput& input, Rng&) override {
    if (mean_.size() == 0) fail("feature_statistics was not fitted on the reference");
    if (input.dim != mean_.size())
      fail("feature_statistics was fitted on {}-d references, got a {}-d query", mean_.size(), input.dim);
    const double s = score(input.query, input.dim);
    return {s > threshold_, std::isfinite(s) ? s : 0.0};
  }

 private:
  double residual(const cv::Mat& row) const {
    const cv::Mat back = pca_->backProject(pca_->project(row));
    return cv::norm(row, back, cv::NORM_L2SQR);
  }
  double score(const float* q, int dim) const {
    if (!mahalanobis_) {
      int outside = 0;
      for (int d = 0; d < dim; ++d) outside += std::abs((q[d] - mean_[d]) / sd_[d]) > z_;
      return static_cast<double>(outside) / dim;
    }
    const cv::Mat row(1, dim, CV_32F, const_cast<float*>(q));
    const cv::Mat proj = pca_->project(row);
    double m = 0;
    for (int j = 0; j < proj.cols; ++j) m += proj.at<float>(0, j) * proj.at<float>(0, j) / std::max(pca_->eigenvalues.at<float>(j), 1e-12f);
    m += residual(row) / residual_scale_;
    return m / (proj.cols + 1);
  }

  bool mahalanobis_;
  double z_;
  int components_;
  double reference_fpr_;
  FeatureRow mean_, sd_;
  std::shared_ptr<const cv::PCA> pca_;  // read-only after fit, shared by clones
  double residual_scale_ = 1.0, threshold_ = 0.0;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::FeatureStatistics>("feature_statistics",
      "flags queries whose descriptor values lie outside the reference's distribution (z-scores or PCA Mahalanobis)",
      {advpr::stringParam("statistic", "zscore", {"zscore", "mahalanobis"}, "which out-of-distribution score"),
       advpr::doubleParam("z", 3.0, 0.0, 1000.0, "zscore: |z| beyond which a dimension counts as outside"),
       advpr::intParam("components", 16, 1, 100000, "mahalanobis: leading PCA components of the reference"),
       advpr::doubleParam("reference_fpr", 0.05, 0.0, 1.0,
                          "threshold = the score exceeded by this share of reference frames")});
}
