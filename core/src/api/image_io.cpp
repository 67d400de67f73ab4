// The kernel's side of advpr/image_io.hpp: loads libadvpr_image_codecs (which
// sits beside libadvpr_api, in the build tree and installed) the first time
// an image is read or written.
#include <advpr/error.hpp>
#include <advpr/image_io.hpp>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <fstream>
#include <mutex>
#include <optional>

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

std::atomic<std::uint64_t> pixel_budget{kDefaultImagePixelBudget};

// Width and height a PNG or JPEG header declares; nothing for other formats or a header cut short.
std::optional<std::pair<std::uint64_t, std::uint64_t>> declaredSize(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<unsigned char, 64 * 1024> head{};
  in.read(reinterpret_cast<char*>(head.data()), head.size());
  const auto n = static_cast<std::size_t>(in.gcount());
  auto be = [&](std::size_t at, int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = v << 8 | head[at + static_cast<std::size_t>(i)];
    return v;
  };
  static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n >= 24 && std::equal(png, png + 8, head.begin())) return std::make_pair(be(16, 4), be(20, 4));
  if (n < 4 || head[0] != 0xFF || head[1] != 0xD8) return std::nullopt;
  // JPEG: walk the marker segments to the first start of frame (SOF0-SOF15 but DHT, JPG and DAC).
  for (std::size_t at = 2; at + 9 < n;) {
    if (head[at] != 0xFF) return std::nullopt;
    const unsigned marker = head[at + 1];
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC)
      return std::make_pair(be(at + 7, 2), be(at + 5, 2));
    at += 2 + be(at + 2, 2);
  }
  return std::nullopt;
}

}  // namespace

std::uint64_t imagePixelBudget() { return pixel_budget.load(); }
ImagePixelBudget::ImagePixelBudget(std::uint64_t max_pixels) : previous_(pixel_budget.exchange(max_pixels)) {}
ImagePixelBudget::~ImagePixelBudget() { pixel_budget.store(previous_); }

cv::Mat readImage(const std::filesystem::path& path) {
  if (const auto size = declaredSize(path); size && size->first * size->second > imagePixelBudget())
    fail("image '{}' declares {}x{} = {} pixels, over the budget of {} (dataset.max_pixels); resize it, or raise "
         "dataset.max_pixels if images this large are meant", path.string(), size->first, size->second,
         size->first * size->second, imagePixelBudget());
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
