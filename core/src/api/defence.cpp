#include <advpr/defence.hpp>
#include <advpr/error.hpp>

namespace advpr {

const char* toString(DefenceSpace space) { return enumName(space); }

cv::Mat Defence::transformImage(const cv::Mat&, Rng&) const {
  fail("this defence works on descriptors, not images (space: feature)");
}

void Defence::transformFeatures(Eigen::Ref<FeatureRow>, Rng&) const {
  fail("this defence works on images, not descriptors (space: image)");
}

cv::Mat defendImage(const Defence& defence, const cv::Mat& image, Rng& rng, const std::string& what) {
  cv::Mat out = defence.transformImage(image, rng);
  if (out.size() != image.size() || out.type() != image.type())
    fail("{}: the defence turned a {}x{} image of type {} into {}x{} of type {}; image defences must keep the size "
         "and type", what, image.cols, image.rows, image.type(), out.cols, out.rows, out.type());
  return out;
}

}  // namespace advpr
