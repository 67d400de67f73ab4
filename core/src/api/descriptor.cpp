#include <advpr/descriptor.hpp>
#include <advpr/error.hpp>

#include <opencv2/imgproc.hpp>

namespace advpr {

cv::Mat greyResized(const cv::Mat& image, cv::Size size) {
  cv::Mat grey, small;
  if (image.channels() == 1) grey = image;
  else cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  cv::resize(grey, small, size, 0, 0, cv::INTER_AREA);
  return small;
}

FeatureMatrix ImageDescriptor::describe(const Traverse& traverse, const ProgressFn& progress) const {
  if (traverse.images.empty())
    fail("descriptor needs images but the {} traverse gives none (it has features: '{}'); use "
         "the 'precomputed' descriptor for feature files",
         traverse.role, traverse.features.string());
  FeatureMatrix out;
  const std::size_t n = traverse.images.size();
  for (std::size_t start = 0; start < n; start += batch_size_) {
    const std::size_t end = std::min(n, start + batch_size_);
    std::vector<cv::Mat> batch;
    for (std::size_t i = start; i < end; ++i) batch.push_back(readImage(traverse.images[i]));
    FeatureMatrix rows = describeImages(batch);
    if (static_cast<std::size_t>(rows.rows()) != batch.size())
      fail("descriptor returned {} rows for a batch of {} images", rows.rows(), batch.size());
    if (out.size() == 0) out.resize(static_cast<Eigen::Index>(n), rows.cols());
    if (rows.cols() != out.cols())
      fail("descriptor returned {} dimensions, earlier batches had {}", rows.cols(), out.cols());
    out.middleRows(static_cast<Eigen::Index>(start), rows.rows()) = rows;
    if (progress) progress(end, n);
  }
  return out;
}

int NetworkDescriptor::dim() const {
  if (dim_ < 0) {
    if (const std::string why = dimUnknownBecause(); !why.empty()) fail("{}", why);
    describeImages({cv::Mat(input_size_, CV_8UC3, cv::Scalar::all(0))});
  }
  return dim_;
}

}  // namespace advpr
