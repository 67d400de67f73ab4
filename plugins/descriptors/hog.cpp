// Whole-image HOG (Dalal & Triggs) as a global descriptor: the image is
// resized to width x height and described as one HOG window, L2-normalised.
#include <advpr/descriptor.hpp>
#include <advpr/error.hpp>

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

namespace advpr {
namespace {
class HogDescriptor : public ImageDescriptor {
 public:
  explicit HogDescriptor(const Params& p)
      : width_(p.get<int>("width")),
        height_(p.get<int>("height")),
        cell_(p.get<int>("cell")),
        bins_(p.get<int>("bins")) {
    if (width_ % cell_ || height_ % cell_ || width_ < 2 * cell_ || height_ < 2 * cell_)
      fail("hog: width {} and height {} must be multiples of cell {} and at least two cells",
           width_, height_, cell_);
    hog_ = cv::HOGDescriptor(cv::Size(width_, height_), cv::Size(2 * cell_, 2 * cell_),
                             cv::Size(cell_, cell_), cv::Size(cell_, cell_), bins_);
  }
  int dim() const override { return static_cast<int>(hog_.getDescriptorSize()); }

  FeatureMatrix describeImages(const std::vector<cv::Mat>& images) const override {
    FeatureMatrix out(static_cast<Eigen::Index>(images.size()), dim());
    std::vector<float> values;
    for (std::size_t i = 0; i < images.size(); ++i) {
      cv::Mat small = greyResized(images[i], cv::Size(width_, height_));
      hog_.compute(small, values);
      Eigen::Map<const FeatureRow> row(values.data(), static_cast<Eigen::Index>(values.size()));
      const float norm = row.norm();
      out.row(static_cast<Eigen::Index>(i)) = norm > 0 ? FeatureRow(row / norm) : FeatureRow(row);
    }
    return out;
  }

 private:
  int width_, height_, cell_, bins_;
  cv::HOGDescriptor hog_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::HogDescriptor>("hog",
      "whole-image HOG on a resized grey image, L2-normalised",
      {advpr::intParam("width", 64, 16, 1024, "resized width (multiple of cell)"),
       advpr::intParam("height", 32, 16, 1024, "resized height (multiple of cell)"),
       advpr::intParam("cell", 8, 2, 64, "HOG cell size in pixels (blocks are 2x2 cells)"),
       advpr::intParam("bins", 9, 2, 36, "orientation bins")});
}
