// libadvpr_image_codecs: the only part of advpr's kernel linked against
// opencv_imgcodecs (see advpr/image_io.hpp for why it is a module). Plain C
// entry points, so the kernel finds them by name; each returns 0 on success
// or writes why it failed into `error`.
#include <opencv2/imgcodecs.hpp>

#include <cstdio>

namespace {
void describe(char* error, std::size_t size, const char* what) { std::snprintf(error, size, "%s", what); }
}  // namespace

extern "C" __attribute__((visibility("default"))) int advpr_image_read(const char* path, cv::Mat* out,
                                                                       char* error, std::size_t error_size) {
  try {
    *out = cv::imread(path, cv::IMREAD_COLOR);
    return 0;
  } catch (const cv::Exception& e) {
    describe(error, error_size, e.err.c_str());
    return 1;
  }
}

extern "C" __attribute__((visibility("default"))) int advpr_image_write(const char* path, const cv::Mat* image,
                                                                        char* error, std::size_t error_size) {
  try {
    if (cv::imwrite(path, *image)) return 0;
    describe(error, error_size, "OpenCV wrote nothing: the extension names no format it writes, or the folder is "
                                "not writable");
  } catch (const cv::Exception& e) {
    describe(error, error_size, e.err.c_str());
  }
  return 1;
}
