#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/image_io.hpp>
#include <advpr/rng.hpp>

#include "data/synthetic.hpp"

#include <opencv2/imgproc.hpp>

namespace advpr {

namespace fs = std::filesystem;

namespace {
cv::Mat panorama(const SyntheticRouteSpec& spec, Rng& rng) {
  const int width = spec.frames * spec.step + spec.width + 8;
  cv::Mat pano(spec.height, width, CV_8UC3, cv::Scalar(90, 90, 90));
  // Floor and ceiling bands give every frame some common structure, as a corridor does.
  cv::rectangle(pano, cv::Rect(0, spec.height * 3 / 4, width, spec.height / 4), cv::Scalar(60, 70, 80), cv::FILLED);
  // Landmarks: boxes of random size and colour, a few per frame width.
  const int count = width / 5;
  for (int k = 0; k < count; ++k) {
    const int w = 3 + static_cast<int>(rng.below(spec.width / 3));
    const int h = 4 + static_cast<int>(rng.below(spec.height * 2 / 3));
    const int x = static_cast<int>(rng.below(width));
    const int y = static_cast<int>(rng.below(spec.height - h / 2));
    const cv::Scalar colour(rng.below(256), rng.below(256), rng.below(256));
    if (rng.below(3) == 0)
      cv::circle(pano, cv::Point(x, y), w / 2 + 2, colour, cv::FILLED);
    else
      cv::rectangle(pano, cv::Rect(x, y, w, h), colour, cv::FILLED);
  }
  return pano;
}

std::string frameName(int i) { return fmt::format("frame-{:05d}.png", i); }
}  // namespace

void generateSyntheticRoute(const fs::path& dir, const SyntheticRouteSpec& spec) {
  if (spec.frames < 2 || spec.width < 8 || spec.height < 8 || spec.step < 1)
    fail("synthetic route needs >= 2 frames of at least 8x8 pixels and step >= 1");
  // In 64 bits: frames x step overflowed int (UBSan) and then OpenCV's sizes.
  const long long panorama_width = static_cast<long long>(spec.frames) * spec.step + spec.width + 8;
  if (spec.frames > kMaxSyntheticFrames || spec.width > 4096 || spec.height > 4096 || spec.step > 4096 ||
      panorama_width * spec.height * 3 > (1LL << 31))
    fail("synthetic route of {} frames of {}x{} pixels, step {}: too large (at most {} frames and a 2 GB panorama)",
         spec.frames, spec.width, spec.height, spec.step, kMaxSyntheticFrames);
  const std::string stamp = fmt::format("frames={} size={}x{} step={} seed={}\n", spec.frames, spec.width,
                                        spec.height, spec.step, spec.seed);
  std::error_code ec;
  if (fs::exists(dir / "route.txt", ec) && readFile(dir / "route.txt") == stamp) return;
  fs::create_directories(dir / "reference");
  fs::create_directories(dir / "query");
  Rng rng(spec.seed);
  const cv::Mat pano = panorama(spec, rng);
  for (int i = 0; i < spec.frames; ++i) {
    const int x = i * spec.step + 4;
    writeImage(dir / "reference" / frameName(i), pano(cv::Rect(x, 0, spec.width, spec.height)));
    // Query pass: +-2 px jitter, dimmer light, sensor noise.
    const int jitter = static_cast<int>(rng.below(5)) - 2;
    cv::Mat view;
    pano(cv::Rect(x + jitter, 0, spec.width, spec.height)).convertTo(view, CV_32FC3, 0.75, 25.0);
    cv::Mat noise(view.size(), CV_32FC3);
    for (int r = 0; r < noise.rows; ++r)
      for (int c = 0; c < noise.cols; ++c)
        noise.at<cv::Vec3f>(r, c) = cv::Vec3f(rng.uniform(-12, 12), rng.uniform(-12, 12), rng.uniform(-12, 12));
    view += noise;
    cv::Mat out;
    view.convertTo(out, CV_8UC3);
    writeImage(dir / "query" / frameName(i), out);
  }
  writeFileAtomic(dir / "route.txt", stamp);
}

}  // namespace advpr
