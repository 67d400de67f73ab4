#include "stream_command.hpp"

#include <advpr/error.hpp>
#include <advpr/image_io.hpp>
#include <advpr/interrupt.hpp>

#include "base/strict_number.hpp"
#include "live/live.hpp"
#include "live_step_json.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>

#include <unistd.h>

namespace advpr_cli {

namespace fs = std::filesystem;

namespace {

const char* kStreamHelp = R"(usage: advpr stream MANIFEST --input VIDEO|CAMERA|FOLDER|- [options] [key=value ...]
       advpr stream MANIFEST --batch [options] [key=value ...]

Runs the live pipeline -- descriptor -> (defence) -> place matcher ->
detector -> navigator -- of one descriptor and one method of a paradigm
manifest on frames arriving one at a time, against the map of the
manifest's reference traverse (built, and its detector fitted, as a run of
the manifest would: features cached alike). Writes one JSON line per frame:
frame, name, reference, reference_name, position (the VPR estimate),
distance, estimate (the robot's position after the detector; null when
excluded), flagged, score, state, latency_ms.

The estimate is the VPR position when the detector accepts it. A flagged
frame follows scenario.rejected_estimate: dead_reckoning moves the last
accepted fix on by the odometry; before any fix (scenario.start: unknown)
that is the middle of the route still ahead of the distance driven, and
with start known, the start plus it. hold_last keeps the last fix (the
route's middle before one); accept takes the VPR position anyway; exclude
writes null.

  --input VIDEO     a video file (OpenCV VideoCapture: avi, mp4, mkv, ...)
  --input N         camera N (where the machine has one)
  --input FOLDER    the images of a folder (jpg, png, ppm, bmp), in name order
  --input -         image paths on standard input, one per line
  --batch           the manifest's query traverse as a run sees it (its
                    descriptor stage and reference index), for comparison
  --odometry FILE   the distance driven before each frame, one number per
                    line, in the map's unit (default: --advance per frame)
  --advance D       the distance driven between frames (default 1; the
                    first frame has 0)
  --descriptor D    the manifest's descriptor to run (default: the first)
  --method M        the manifest's method to run (default: the first)
  --frames N        stop after N frames
)";

using FrameSource = std::function<std::optional<std::pair<cv::Mat, std::string>>()>;

bool isImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".ppm" || ext == ".pgm" || ext == ".bmp";
}

FrameSource folderSource(const fs::path& folder) {
  auto files = std::make_shared<std::vector<fs::path>>();
  for (const auto& e : fs::directory_iterator(folder))
    if (e.is_regular_file() && isImageFile(e.path())) files->push_back(e.path());
  std::sort(files->begin(), files->end());
  if (files->empty()) advpr::fail("--input '{}': the folder holds no images (jpg, png, ppm, pgm, bmp)", folder.string());
  auto next = std::make_shared<std::size_t>(0);
  return [files, next]() -> std::optional<std::pair<cv::Mat, std::string>> {
    if (*next >= files->size()) return std::nullopt;
    const fs::path& p = (*files)[(*next)++];
    return std::make_pair(advpr::readImage(p), p.filename().string());
  };
}

FrameSource stdinSource() {
  return []() -> std::optional<std::pair<cv::Mat, std::string>> {
    std::string line;
    while (std::getline(std::cin, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();  // a list written on Windows
      if (line.empty()) continue;
      return std::make_pair(advpr::readImage(line), fs::path(line).filename().string());
    }
    return std::nullopt;
  };
}

FrameSource videoSource(const std::string& input) {
  auto capture = std::make_shared<cv::VideoCapture>();
  const bool camera = !input.empty() && std::all_of(input.begin(), input.end(), ::isdigit);
  const auto device = camera ? advpr::strictWhole(input, 9999) : std::nullopt;
  if (camera && !device) advpr::fail("--input '{}': a camera number is at most 9999 (a video or folder name is not all digits)", input);
  if (camera ? !capture->open(static_cast<int>(*device)) : !capture->open(input))
    advpr::fail("--input '{}': OpenCV cannot open it as a {} (is the codec installed? ffmpeg decodes what OpenCV's "
                "VideoCapture reads)", input, camera ? "camera" : "video");
  auto index = std::make_shared<int>(0);
  return [capture, index]() -> std::optional<std::pair<cv::Mat, std::string>> {
    cv::Mat frame;
    if (!capture->read(frame) || frame.empty()) return std::nullopt;
    return std::make_pair(frame, std::to_string((*index)++));
  };
}

std::function<double(int)> odometrySource(const std::string& file, double advance) {
  if (file.empty()) return [advance](int frame) { return frame == 0 ? 0.0 : advance; };
  std::ifstream in(file);
  if (!in) advpr::fail("--odometry '{}': cannot read it", file);
  auto values = std::make_shared<std::vector<double>>();
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    char* end = nullptr;
    const double v = std::strtod(line.c_str(), &end);
    if (end == line.c_str() || *end != '\0' || !std::isfinite(v))
      advpr::fail("--odometry '{}' line {}: '{}' is not a finite number (one distance per line)", file, n, line);
    values->push_back(v);
  }
  return [values, file](int frame) {
    if (frame >= static_cast<int>(values->size()))
      advpr::fail("--odometry '{}' has {} values; frame {} has none (one line per frame)", file, values->size(), frame);
    return (*values)[static_cast<std::size_t>(frame)];
  };
}


}  // namespace

// --advance: a finite distance, not negative ("abc" was "unexpected error: stod").
double distance(const std::string& text) {
  const auto d = advpr::strictDouble(text);
  if (!d || !std::isfinite(*d) || *d < 0)
    advpr::fail("--advance '{}': the distance driven between frames is a finite number, 0 or more", text);
  return *d;
}

// --frames: a whole number ("-5" meant unlimited, "abc" was "unexpected error: stol").
long frameCount(const std::string& text) {
  const auto n = advpr::strictWhole(text, 1'000'000'000);
  if (!n) advpr::fail("--frames '{}': the number of frames to stream is a whole number from 0 to 1000000000 "
                      "(leave it out to stream until the input ends)", text);
  return static_cast<long>(*n);
}

// The JSON lines go to the process's standard output as it was when the
// stream began; file descriptor 1 then points at stderr, so whatever a
// plugin prints (Python's print, printf) lands in the log, not in the lines
// a reader parses. A line that cannot be written (a full disk, a closed
// pipe) fails the stream.
class JsonLines {
 public:
  JsonLines() {
    std::cout.flush();
    const int fd = ::dup(1);
    if (fd < 0 || !(file_ = ::fdopen(fd, "w")))
      advpr::fail("advpr stream: standard output is not open ({}); give it a file or a pipe", std::strerror(errno));
    if (::dup2(2, 1) < 0) advpr::fail("advpr stream: cannot point plugin output at stderr ({})", std::strerror(errno));
  }
  ~JsonLines() {
    if (file_) std::fclose(file_);
  }
  JsonLines(const JsonLines&) = delete;
  JsonLines& operator=(const JsonLines&) = delete;
  void write(const std::string& line) {
    if (std::fputs(line.c_str(), file_) < 0 || std::fputc('\n', file_) < 0 || std::fflush(file_) != 0)
      advpr::fail("advpr stream: cannot write to standard output ({}); nothing after this frame was written",
                  std::strerror(errno));
  }

 private:
  std::FILE* file_ = nullptr;
};

int streamCommand(int argc, char** argv) {
  for (int i = 2; i < argc; ++i)
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) return std::cout << kStreamHelp, 0;
  if (argc < 3) return std::cout << kStreamHelp, 2;
  advpr::LiveOptions options;
  options.log = &std::cerr;
  std::string input, odometry_file;
  double advance = 1.0;
  bool batch = false;
  long frames = -1;  // unlimited
  JsonLines out;     // stdout is advpr's from here on: a plugin's prints go to stderr
  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](const char* flag) {
      if (i + 1 >= argc) advpr::fail("{} needs a value (advpr stream --help)", flag);
      return std::string(argv[++i]);
    };
    if (arg == "--input") input = value("--input");
    else if (arg == "--batch") batch = true;
    else if (arg == "--odometry") odometry_file = value("--odometry");
    else if (arg == "--advance") advance = distance(value("--advance"));
    else if (arg == "--descriptor") options.descriptor = value("--descriptor");
    else if (arg == "--method") options.method = value("--method");
    else if (arg == "--frames") frames = frameCount(value("--frames"));
    else if (arg.rfind("--", 0) == 0) advpr::fail("advpr stream: unknown option '{}' (advpr stream --help)", arg);
    else options.overrides.push_back(arg);
  }
  if (batch == !input.empty()) advpr::fail("advpr stream: give one of --input SOURCE or --batch (advpr stream --help)");
  advpr::Registry registry;
  advpr::LivePipeline pipeline(argv[2], registry, options);
  const auto odometry = odometrySource(odometry_file, advance);
  FrameSource source;
  if (!batch) {
    std::error_code ec;
    source = input == "-" ? stdinSource() : fs::is_directory(input, ec) ? folderSource(input) : videoSource(input);
  }
  std::cerr << fmt::format("advpr stream: descriptor {}, method {}, map of {} references ({})\n",
                           pipeline.descriptorLabel(), pipeline.methodName(), pipeline.referenceCount(), pipeline.unit());
  for (int frame = 0; frames < 0 || frame < frames; ++frame) {
    advpr::checkInterrupt();
    advpr::LiveStep step;
    std::string name;
    if (batch) {
      if (frame >= pipeline.batchQueryCount()) break;
      step = pipeline.stepBatchFrame(frame, odometry(frame));
      name = std::to_string(frame);
    } else {
      auto next = source();
      if (!next) break;
      name = next->second;
      step = pipeline.step(next->first, odometry(frame));
    }
    // A file name that is not UTF-8 is written with U+FFFD in place of the bytes JSON cannot hold.
    out.write(toJson(step, name).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  }
  return 0;
}

}  // namespace advpr_cli
