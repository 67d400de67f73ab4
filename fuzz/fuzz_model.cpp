// The learned detectors' model reader (LearnedDetector::loadModel, OpenCV
// FileStorage underneath) on arbitrary bytes: an unreadable, truncated,
// edited or foreign model file is an advpr::Error naming it, never a crash.
#include "fuzz_support.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/learned_detector.hpp>

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>

namespace {

// A detector with integrity_monitor's twelve feature names, so the corpus's
// real model is read all the way through.
class FuzzDetector : public advpr::ClonableDetector<FuzzDetector, advpr::LearnedDetector> {
 public:
  explicit FuzzDetector(const advpr::Params& p) : advpr::ClonableDetector<FuzzDetector, advpr::LearnedDetector>(p) {}
  std::vector<float> features(const advpr::DetectionInput&) const override { return std::vector<float>(12, 0.f); }
  std::vector<std::string> featureNames() const override {
    return {"best",   "ratio_best_second", "ratio_best_5th", "ratio_best_10th", "row_mean",     "row_spread",
            "best_z", "valley_depth",      "valley_width",   "softmax_entropy", "second_apart", "top10_apart"};
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("advpr-fuzz-model-" + std::to_string(::getpid()) + ".yml");
  advpr::writeFileAtomic(file, std::string(reinterpret_cast<const char*>(data), size));
  for (const char* kind : {"logistic_regression", "random_trees", "svm_rbf"}) {
    const auto params = advpr::Params::resolve(advpr::learnedDetectorParams(), {{"classifier", std::string(kind)}}, "fuzz");
    FuzzDetector detector(params);
    fuzz::expectCleanErrors([&] { detector.loadModel(file); });
  }
  return 0;
}
