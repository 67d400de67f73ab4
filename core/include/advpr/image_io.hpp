// Image files in and out of the kernel. OpenCV's codecs (opencv_imgcodecs,
// which pulls in GDAL, GDCM, libheif, x265 and some 120 other libraries:
// 0.17 s to load on the 2-core VM) live in a module the kernel loads the
// first time an image is read or written, so a run whose features are cached
// does not pay for them at start-up.
#pragma once
#include <opencv2/core.hpp>

#include <cstdint>
#include <filesystem>

namespace advpr {

// Reads an image (8-bit BGR) or throws an advpr::Error naming the file and the fix.
// A PNG or JPEG whose header declares more than imagePixelBudget() pixels is
// refused before it is decoded (a 20000x20000 PNG took 1.6 GB).
cv::Mat readImage(const std::filesystem::path& path);

// The pixel budget of one image (dataset.max_pixels; 50,000,000 by default),
// set for the length of a run as ThreadLimit sets its threads.
inline constexpr std::uint64_t kDefaultImagePixelBudget = 50'000'000;
std::uint64_t imagePixelBudget();
class ImagePixelBudget {
 public:
  explicit ImagePixelBudget(std::uint64_t max_pixels);
  ~ImagePixelBudget();
  ImagePixelBudget(const ImagePixelBudget&) = delete;
  ImagePixelBudget& operator=(const ImagePixelBudget&) = delete;

 private:
  std::uint64_t previous_;
};
// Writes `image` in the format its extension names (.png, .jpg ...), or
// throws an advpr::Error naming the file.
void writeImage(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace advpr
