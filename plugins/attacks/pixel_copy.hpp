// Copies the selected pixels of `source` into `target` (same size and type).
#pragma once
#include <advpr/error.hpp>

#include <cstring>
#include <opencv2/core.hpp>
#include <vector>

namespace advpr {
inline void copyPixels(cv::Mat& target, const cv::Mat& source, const std::vector<int>& locations) {
  if (source.size() != target.size() || source.type() != target.type())
    fail("image attack source is {}x{} type {}, the query is {}x{} type {}: all images of a "
         "dataset must share one size",
         source.cols, source.rows, source.type(), target.cols, target.rows, target.type());
  const std::size_t pixel = target.elemSize();
  for (int loc : locations) {
    const int r = loc / target.cols, c = loc % target.cols;
    std::memcpy(target.ptr(r) + c * pixel, source.ptr(r) + c * pixel, pixel);
  }
}
}  // namespace advpr
