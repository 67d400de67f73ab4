// Smoothing defences: Gaussian blur and the median filter (Xu et al. 2018,
// "feature squeezing"). Both remove isolated pixel changes; the median also
// keeps edges.
#include "image_defence.hpp"

#include <opencv2/imgproc.hpp>

namespace advpr {
namespace {
class BlurDefence : public ImageDefence {
 public:
  explicit BlurDefence(const Params& p) : ImageDefence(p), sigma_(p.getDouble("sigma")) {}
  cv::Mat transformImage(const cv::Mat& image, Rng&) const override {
    checkDefendable(image, "blur");
    cv::Mat out;
    cv::GaussianBlur(image, out, {0, 0}, sigma_, sigma_, cv::BORDER_REFLECT101);
    return out;
  }

 private:
  double sigma_;
};

class MedianDefence : public ImageDefence {
 public:
  explicit MedianDefence(const Params& p) : ImageDefence(p), size_(p.get<int>("size")) {
    if (size_ % 2 == 0) fail("median: size must be odd (3, 5, 7, ...), got {}", size_);
  }
  cv::Mat transformImage(const cv::Mat& image, Rng&) const override {
    checkDefendable(image, "median");
    cv::Mat out;
    cv::medianBlur(image, out, size_);
    return out;
  }

 private:
  int size_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::BlurDefence>("blur", "Gaussian blur of every query image (image defence)",
      {advpr::doubleParam("sigma", 1.0, 0.1, 20.0, "standard deviation in pixels"), advpr::onReferenceParam(true)});
  registrar.add<advpr::MedianDefence>("median", "median filter of every query image (image defence, feature squeezing)",
      {advpr::intParam("size", 3, 3, 15, "odd window side in pixels"), advpr::onReferenceParam(true)});
}
