// The kernel's side of advpr/image_io.hpp: loads libadvpr_image_codecs (which
// sits beside libadvpr_api, in the build tree and installed) the first time
// an image is read or written.
#include <advpr/error.hpp>
#include <advpr/image_io.hpp>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include <array>
#include <mutex>

namespace advpr {

namespace {

using ReadFn = int(const char*, cv::Mat*, char*, std::size_t);
using WriteFn = int(const char*, const cv::Mat*, char*, std::size_t);

struct Codecs {
  boost::dll::shared_library library;
  ReadFn* read = nullptr;
  WriteFn* write = nullptr;
};

const Codecs& codecs() {
  static Codecs loaded;
  static std::once_flag once;
  std::call_once(once, [] {
    const boost::dll::fs::path module = boost::dll::this_line_location().parent_path() / "libadvpr_image_codecs.so";
    boost::dll::fs::error_code error;
    loaded.library.load(module, error, boost::dll::load_mode::rtld_lazy);
    if (error || !loaded.library.has("advpr_image_read") || !loaded.library.has("advpr_image_write"))
      fail("cannot load advpr's image codecs module '{}' ({}): it is built and installed beside "
           "libadvpr_api; rebuild or reinstall advpr",
           module.string(), error ? error.message() : "it lacks advpr_image_read/advpr_image_write");
    loaded.read = &loaded.library.get<ReadFn>("advpr_image_read");
    loaded.write = &loaded.library.get<WriteFn>("advpr_image_write");
  });
  return loaded;
}

}  // namespace

cv::Mat readImage(const std::filesystem::path& path) {
  cv::Mat image;
  std::array<char, 512> why{};
  if (codecs().read(path.c_str(), &image, why.data(), why.size()) != 0)
    // OpenCV refuses images whose header declares more than 2^30 pixels (or a
    // broken header) with an assertion; say which file and what to do.
    fail("cannot read image '{}': OpenCV refused it ({}); a header declaring an enormous size (over 2^30 pixels) "
         "or a corrupt file -- resize or re-encode the image",
         path.string(), why.data());
  if (image.empty())
    fail("cannot read image '{}': the file is missing or not an image; check the dataset's "
         "images folder and glob",
         path.string());
  return image;
}

void writeImage(const std::filesystem::path& path, const cv::Mat& image) {
  std::array<char, 512> why{};
  if (codecs().write(path.c_str(), &image, why.data(), why.size()) != 0)
    fail("cannot write image '{}': {} (use a .png or .jpg name in a writable folder)", path.string(), why.data());
}

}  // namespace advpr
