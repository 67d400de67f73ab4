// JPEG re-encoding (Dziugaite et al. 2016; Das et al. 2017): the 8x8 DCT
// quantisation removes much of a small high-frequency perturbation.
#include "image_defence.hpp"

#include <opencv2/imgcodecs.hpp>

namespace advpr {
namespace {
class JpegDefence : public ImageDefence {
 public:
  explicit JpegDefence(const Params& p) : ImageDefence(p), quality_(p.get<int>("quality")) {}
  cv::Mat transformImage(const cv::Mat& image, Rng&) const override {
    checkDefendable(image, "jpeg");
    std::vector<uchar> bytes;
    if (!cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, quality_}))
      fail("defence 'jpeg': OpenCV could not encode a {}x{} image", image.cols, image.rows);
    return cv::imdecode(bytes, image.channels() == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  }

 private:
  int quality_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::JpegDefence>("jpeg", "re-encodes every query image as JPEG (image defence)",
      {advpr::intParam("quality", 75, 1, 100, "JPEG quality (lower removes more, and more of the scene)"),
       advpr::onReferenceParam(true)});
}
