// Bit-depth reduction (Xu et al. 2018, "feature squeezing"): every channel
// quantised to 2^bits levels, so changes smaller than a level vanish.
#include "image_defence.hpp"

namespace advpr {
namespace {
class BitDepthDefence : public ImageDefence {
 public:
  explicit BitDepthDefence(const Params& p) : ImageDefence(p), bits_(p.get<int>("bits")) {}
  cv::Mat transformImage(const cv::Mat& image, Rng&) const override {
    checkDefendable(image, "bit_depth");
    // Level k of 2^bits - 1 maps back to round(k * 255 / (2^bits - 1)), so
    // black and white survive and levels are spread over the whole range.
    const int levels = (1 << bits_) - 1;
    cv::Mat lut(1, 256, CV_8U);
    for (int v = 0; v < 256; ++v)
      lut.at<uchar>(v) = cv::saturate_cast<uchar>(std::lround(std::lround(v * levels / 255.0) * 255.0 / levels));
    cv::Mat out;
    cv::LUT(image, lut, out);
    return out;
  }

 private:
  int bits_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::BitDepthDefence>("bit_depth", "reduces every query image to fewer bits per channel (image defence)",
      {advpr::intParam("bits", 4, 1, 8, "bits kept per channel"), advpr::onReferenceParam(true)});
}
