// Patch-normalised downsampled thumbnail (SeqSLAM, Milford & Wyeth 2012):
// grey image resized to width x height, then every patch x patch block
// normalised to zero mean and unit variance, which removes illumination change.
#include <advpr/descriptor.hpp>
#include <advpr/error.hpp>

#include <opencv2/imgproc.hpp>

namespace advpr {
namespace {
class ThumbnailDescriptor : public ImageDescriptor {
 public:
  explicit ThumbnailDescriptor(const Params& p)
      : width_(p.get<int>("width")),
        height_(p.get<int>("height")),
        patch_(p.get<int>("patch")) {
    if (patch_ > 0 && (width_ % patch_ || height_ % patch_))
      fail("thumbnail: width {} and height {} must be multiples of patch {}", width_, height_, patch_);
  }
  int dim() const override { return width_ * height_; }

  FeatureMatrix describeImages(const std::vector<cv::Mat>& images) const override {
    FeatureMatrix out(static_cast<Eigen::Index>(images.size()), dim());
    for (std::size_t i = 0; i < images.size(); ++i) {
      cv::Mat small = greyResized(images[i], cv::Size(width_, height_));
      small.convertTo(small, CV_32F, 1.0 / 255.0);
      if (patch_ > 0) normalisePatches(small);
      for (int r = 0; r < height_; ++r)
        for (int c = 0; c < width_; ++c) out(static_cast<Eigen::Index>(i), r * width_ + c) = small.at<float>(r, c);
    }
    return out;
  }

 private:
  void normalisePatches(cv::Mat& image) const {
    for (int r = 0; r < height_; r += patch_)
      for (int c = 0; c < width_; c += patch_) {
        cv::Mat block = image(cv::Rect(c, r, patch_, patch_));
        cv::Scalar mean, stddev;
        cv::meanStdDev(block, mean, stddev);
        // A flat patch carries no information: map it to zeros, not NaN.
        const double scale = stddev[0] > 1e-6 ? 1.0 / stddev[0] : 0.0;
        block.convertTo(block, CV_32F, scale, -mean[0] * scale);
      }
  }
  int width_, height_, patch_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::ThumbnailDescriptor>("thumbnail",
      "patch-normalised downsampled grey thumbnail (SeqSLAM-style), width*height dimensions",
      {advpr::intParam("width", 32, 1, 1024, "thumbnail width in pixels"),
       advpr::intParam("height", 16, 1, 1024, "thumbnail height in pixels"),
       advpr::intParam("patch", 8, 0, 1024, "patch-normalisation block size; 0 = off")});
}
