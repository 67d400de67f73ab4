// Image files in and out of the kernel. OpenCV's codecs (opencv_imgcodecs,
// which pulls in GDAL, GDCM, libheif, x265 and some 120 other libraries:
// 0.17 s to load on the 2-core VM) live in a module the kernel loads the
// first time an image is read or written, so a run whose features are cached
// does not pay for them at start-up.
#pragma once
#include <opencv2/core.hpp>

#include <filesystem>

namespace advpr {

// Reads an image (8-bit BGR) or throws an advpr::Error naming the file and the fix.
cv::Mat readImage(const std::filesystem::path& path);
// Writes `image` in the format its extension names (.png, .jpg ...), or
// throws an advpr::Error naming the file.
void writeImage(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace advpr
