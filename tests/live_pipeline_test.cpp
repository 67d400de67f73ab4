// The live pipeline against the batch run of the same frames: a video of
// Gardens Point's day_right traverse (written with OpenCV's VideoWriter,
// lossless FFV1), streamed frame by frame, gives every frame the estimate,
// flag and state of the batch path (the run's descriptor stage and reference
// index over the same traverse).
#include <advpr/image_io.hpp>

#include "live/live.hpp"

#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <filesystem>

namespace fs = std::filesystem;

namespace {

fs::path gardensPoint() { return fs::path(ADVPR_SHARED_DIR) / "data" / "gardenspoint"; }

std::vector<fs::path> traverse(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".jpg") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

void expectSameAsBatch(const std::string& descriptor, const std::string& method) {
  const fs::path data = gardensPoint();
  if (!fs::exists(data / "day_right")) GTEST_SKIP() << "../shared/data/gardenspoint is absent: skipping the live test";
  setenv("ADVPR_DATA", fs::absolute(fs::path(ADVPR_SHARED_DIR) / "data").c_str(), 1);
  setenv("ADVPR_MODELS", fs::absolute(fs::path(ADVPR_SHARED_DIR) / "models").c_str(), 1);
  const fs::path work = fs::temp_directory_path() / ("advpr-live-" + std::to_string(::getpid()));
  fs::create_directories(work);
  const fs::path video = work / "day_right.avi";
  const auto frames = traverse(data / "day_right");
  {
    const cv::Mat first = advpr::readImage(frames.front());
    cv::VideoWriter writer(video.string(), cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 10.0, first.size());
    ASSERT_TRUE(writer.isOpened()) << "OpenCV cannot write FFV1 video here";
    for (const auto& f : frames) writer.write(advpr::readImage(f));
  }
  advpr::LiveOptions options;
  options.descriptor = descriptor;
  options.method = method;
  options.overrides = {"cache_dir=" + (work / "cache").string()};
  const fs::path manifest = fs::path(ADVPR_SOURCE_DIR) / "experiments" / "live-gardenspoint.yaml";
  advpr::Registry registry;
  advpr::LivePipeline live(manifest, registry, options);
  advpr::LivePipeline batch(manifest, registry, options);
  cv::VideoCapture capture(video.string());
  ASSERT_TRUE(capture.isOpened());
  int frame = 0, flagged = 0;
  for (cv::Mat image; capture.read(image); ++frame) {
    const double odometry = frame == 0 ? 0.0 : 1.0;
    const advpr::LiveStep s = live.step(image, odometry);
    const advpr::LiveStep b = batch.stepBatchFrame(frame, odometry);
    ASSERT_EQ(s.reference, b.reference) << "frame " << frame;
    ASSERT_EQ(s.flagged, b.flagged) << "frame " << frame;
    ASSERT_EQ(s.state, b.state) << "frame " << frame;
    ASSERT_EQ(s.estimate.has_value(), b.estimate.has_value()) << "frame " << frame;
    if (s.estimate) ASSERT_DOUBLE_EQ(*s.estimate, *b.estimate) << "frame " << frame;
    ASSERT_NEAR(s.distance, b.distance, 1e-4) << "frame " << frame;
    ASSERT_EQ(s.score.has_value(), b.score.has_value());
    if (s.score) ASSERT_NEAR(*s.score, *b.score, 1e-3 * std::max(1.0, std::abs(*b.score))) << "frame " << frame;
    flagged += s.flagged;
  }
  EXPECT_EQ(frame, static_cast<int>(frames.size())) << "the video holds every frame";
  EXPECT_EQ(frame, batch.batchQueryCount());
  EXPECT_GT(flagged, 0) << "the detector flags some clean frames (a test that a flag can differ)";
  EXPECT_LT(flagged, frame);
  fs::remove_all(work);
}

}  // namespace

TEST(LivePipeline, GardensPointVideoMatchesTheBatchRunFrameForFrame) {
  expectSameAsBatch("hog-64x32", "seq_feature_pca");
}

TEST(LivePipeline, CnnDescriptorWithTemporalDetectorMatchesTheBatchRun) {
  if (!fs::exists(fs::path(ADVPR_SHARED_DIR) / "models" / "squeezenet1_0_features.onnx"))
    GTEST_SKIP() << "../shared/models is absent";
  expectSameAsBatch("squeezenet-gem", "temporal");
}
