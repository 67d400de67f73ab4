#include <advpr/defence.hpp>
#include <advpr/error.hpp>

namespace advpr {

const char* toString(DefenceSpace space) { return space == DefenceSpace::Image ? "image" : "feature"; }

cv::Mat Defence::transformImage(const cv::Mat&, Rng&) const {
  fail("this defence works on descriptors, not images (space: feature)");
}

void Defence::transformFeatures(Eigen::Ref<FeatureRow>, Rng&) const {
  fail("this defence works on images, not descriptors (space: image)");
}

}  // namespace advpr
