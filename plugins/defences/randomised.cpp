// Randomised defences: the transformation is drawn anew for every image, so
// an adversary cannot optimise against one fixed function (Xie et al. 2018:
// random resizing and padding; additive Gaussian noise). Queries only, by
// default: the reference map is built once.
#include "image_defence.hpp"

#include <opencv2/imgproc.hpp>

namespace advpr {
namespace {
class ResizePadDefence : public ImageDefence {
 public:
  explicit ResizePadDefence(const Params& p) : ImageDefence(p), min_scale_(p.getDouble("min_scale")) {}
  bool isRandom() const override { return true; }
  cv::Mat transformImage(const cv::Mat& image, Rng& rng) const override {
    checkDefendable(image, "resize_pad");
    // Shrink to a random scale, then place it at a random offset in a frame
    // of the original size (zero padding), as Xie et al. do before the network.
    const double scale = rng.uniform(min_scale_, 1.0);
    const int w = std::max(1, static_cast<int>(std::lround(image.cols * scale)));
    const int h = std::max(1, static_cast<int>(std::lround(image.rows * scale)));
    cv::Mat small;
    cv::resize(image, small, {w, h}, 0, 0, cv::INTER_AREA);
    const int left = static_cast<int>(rng.below(static_cast<std::uint64_t>(image.cols - w + 1)));
    const int top = static_cast<int>(rng.below(static_cast<std::uint64_t>(image.rows - h + 1)));
    cv::Mat out = cv::Mat::zeros(image.size(), image.type());
    small.copyTo(out(cv::Rect(left, top, w, h)));
    return out;
  }

 private:
  double min_scale_;
};

class NoiseDefence : public ImageDefence {
 public:
  explicit NoiseDefence(const Params& p) : ImageDefence(p), sigma_(p.getDouble("sigma")) {}
  bool isRandom() const override { return true; }
  cv::Mat transformImage(const cv::Mat& image, Rng& rng) const override {
    checkDefendable(image, "noise");
    cv::Mat out = image.clone();
    const int values = image.cols * image.channels();
    for (int r = 0; r < out.rows; ++r) {
      uchar* row = out.ptr<uchar>(r);
      for (int c = 0; c < values; ++c) row[c] = cv::saturate_cast<uchar>(row[c] + sigma_ * rng.normal());
    }
    return out;
  }

 private:
  double sigma_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::ResizePadDefence>("resize_pad",
      "random resize and zero padding of every query image (image defence, Xie et al. 2018)",
      {advpr::doubleParam("min_scale", 0.85, 0.1, 1.0, "smallest scale drawn (uniform in [min_scale, 1])"),
       advpr::onReferenceParam(false)});
  registrar.add<advpr::NoiseDefence>("noise", "additive Gaussian noise on every query image (image defence)",
      {advpr::doubleParam("sigma", 8.0, 0.0, 128.0, "standard deviation in 8-bit pixel units"),
       advpr::onReferenceParam(false)});
}
