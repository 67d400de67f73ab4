// The detector contract: fit, clone determinism, ground truth declared.
#include "conformance/common.hpp"

#include <unistd.h>

namespace advpr::conformance {

// A small map and query stream for detectors: distances, positions,
// odometry and images as the loop would give them.
struct DetectorWorld {
  static constexpr int kRefs = 30, kDim = 16;
  FeatureMatrix reference = randomMatrix(kRefs, kDim, 5), query = randomMatrix(1, kDim, 9);
  std::vector<double> positions;
  std::vector<cv::Mat> images;
  std::vector<float> distances = std::vector<float>(kRefs);
  cv::Mat query_image = randomImage(24, 32, 11);
  FeatureMatrix calibration_queries, calibration_distances;
  std::vector<std::uint8_t> calibration_tune;  // alternate rows tune, as a run's alternate blocks do
  DetectorWorld() {
    for (int r = 0; r < kRefs; ++r) positions.push_back(r);
    for (int r = 0; r < kRefs; ++r) images.push_back(randomImage(24, 32, 100 + r));
    // Clean calibration queries: each reference slightly perturbed, as the clean steps below are.
    calibration_queries = reference + 0.05f * randomMatrix(kRefs, kDim, 7);
    calibration_distances.resize(kRefs, kRefs);
    for (int q = 0; q < kRefs; ++q)
      for (int r = 0; r < kRefs; ++r)
        calibration_distances(q, r) = (reference.row(r) - calibration_queries.row(q)).norm();
    for (int q = 0; q < kRefs; ++q) calibration_tune.push_back(q % 2);
  }
  DetectorSetup setup() const {
    DetectorSetup s;
    s.reference = &reference;
    s.reference_position = &positions;
    s.reference_images = &images;
    s.descriptor = "conformance";
    s.dataset = "conformance";
    s.calibration_queries = &calibration_queries;
    s.calibration_distances = &calibration_distances;
    s.calibration_tune = &calibration_tune;
    s.calibration_images = &images;  // stand-ins: the reference images
    return s;
  }
  // What a feature-space run hands fit(): no images anywhere.
  DetectorSetup featureSpaceSetup() const {
    DetectorSetup s = setup();
    s.reference_images = nullptr;
    s.calibration_images = nullptr;
    return s;
  }
  // Input of step `step`; odd steps get a query far from every reference.
  DetectionInput input(int step, bool truth_wanted) {
    FeatureRow q = reference.row(step % kRefs) + (step % 2 ? 3.0f : 0.05f) * randomMatrix(1, kDim, 50 + step);
    query.row(0) = q;
    int best = 0;
    for (int r = 0; r < kRefs; ++r) {
      distances[r] = (reference.row(r) - q).norm();
      if (distances[r] < distances[best]) best = r;
    }
    std::vector<float> sorted(distances);
    std::sort(sorted.begin(), sorted.end());
    SeenQuery seen;
    seen.query = query.data();
    seen.dim = kDim;
    seen.distances = distances.data();
    seen.reference_count = kRefs;
    seen.matched_reference = best;
    seen.matched_position = positions[best];
    seen.best_distance = sorted[0];
    seen.second_distance = sorted[1];
    seen.image = &query_image;
    RobotBelief belief;
    if (step > 0) belief.previous_estimate = (step - 1) % kRefs;
    belief.odometry = 1.0;
    std::optional<DetectionTruth> truth;
    if (truth_wanted) truth = DetectionTruth{step % 2 == 1, step % 2 == 0};
    DetectionInput in = detectionInput(step, seen, belief, truth);
    return in;
  }
};

namespace {

// The plugin's detector fitted on the world -- a learned one with a model
// trained on the world's inputs, saved and reloaded -- and what fitting
// violated (null when it is no detector, or its features are malformed).
std::unique_ptr<Detector> fittedOnWorld(const LoadedPlugin& p, DetectorWorld& world, Violations& v) {
  auto a = makeAs<Detector>(p);
  if (!a) {
    v.push_back(p.info.name + ": does not implement advpr::Detector");
    return nullptr;
  }
  const FeatureMatrix reference_copy = world.reference;
  a->fit(world.setup());
  if (auto* learned = dynamic_cast<LearnedDetector*>(a.get()); learned && !learned->hasModel()) {
    const auto names = learned->featureNames();
    FeatureMatrix x(40, static_cast<Eigen::Index>(names.size()));
    std::vector<int> labels;
    for (int step = 0; step < 40; ++step) {
      const auto f = learned->features(world.input(step, false));
      if (f.size() != names.size()) {
        v.push_back(fmt::format("{}: {} features for {} names", p.info.name, f.size(), names.size()));
        return nullptr;
      }
      for (std::size_t k = 0; k < f.size(); ++k) x(step, static_cast<Eigen::Index>(k)) = f[k];
      labels.push_back(step % 2);
    }
    const auto model = std::filesystem::temp_directory_path() / fmt::format("advpr-conformance-{}-{}.yml", p.info.name, getpid());
    learned->train(x, labels, 1,
                   {{"key", "conformance"}, {"descriptor", "conformance"}, {"descriptor_dim", std::to_string(world.reference.cols())},
                    {"dataset", "conformance"}},
                   model);
    auto reloaded = makeAs<Detector>(p, {{"model", model.string()}});
    reloaded->fit(world.setup());
    for (int step = 0; step < 20; ++step) {
      Rng r1(step), r2(step);
      if (a->detect(world.input(step, false), r1).score != reloaded->detect(world.input(step, false), r2).score)
        v.push_back(fmt::format("{}: a reloaded model scores step {} differently", p.info.name, step));
    }
    std::filesystem::remove(model);
  }
  if (world.reference != reference_copy) v.push_back(p.info.name + ": fit() wrote the reference");
  return a;
}

}  // namespace

Violations checkDetectorFit(const LoadedPlugin& p) {
  DetectorWorld world;
  Violations v;
  fittedOnWorld(p, world, v);
  // The shapes a feature-space run gives (no images; the calibration rows and distances whatever the detector
  // reads at each step): fit, then score one query (issue 42: a run's fit() met other arrays than check-plugin's).
  auto run_shaped = makeAs<Detector>(p);
  if (run_shaped && !run_shaped->needsImages() && !run_shaped->usesGroundTruth() &&
      !dynamic_cast<LearnedDetector*>(run_shaped.get())) {
    run_shaped->fit(world.featureSpaceSetup());
    DetectionInput one = world.input(1, false);
    one.image = nullptr;
    if (!run_shaped->needsDistances()) one.distances = nullptr;
    Rng rng(1);
    const double score = run_shaped->detect(one, rng).score;
    if (!std::isfinite(score))
      v.push_back(fmt::format("{}: fitted on a feature-space run's arrays (no images), it scores a query {}",
                              p.info.name, score));
  }
  return v;
}

Violations checkDetectorClones(const LoadedPlugin& p) {
  DetectorWorld world;
  Violations ignored, v;  // fitting's own violations are checkDetectorFit's
  auto a = fittedOnWorld(p, world, ignored);
  if (!a) return v;
  auto b = a->clone();
  const bool truth = a->usesGroundTruth();
  for (int pass = 0; pass < 2; ++pass) {
    a->reset();
    b->reset();
    for (int step = 0; step < 200; ++step) {
      const DetectionInput input = world.input(step, truth);
      Rng r1(step), r2(step);
      const auto x = a->detect(input, r1), y = b->detect(input, r2);
      // NaN is reported as NaN, once per step; a clone that gives the same NaN is deterministic.
      if (!std::isfinite(x.score)) v.push_back(fmt::format("{}: non-finite score ({}) at step {}", p.info.name, x.score, step));
      const bool same_score = x.score == y.score || (std::isnan(x.score) && std::isnan(y.score));
      if (x.attacked != y.attacked || !same_score)
        v.push_back(fmt::format("{}: a clone is not deterministic at step {} (pass {})", p.info.name, step, pass));
    }
  }
  return v;
}

Violations checkDetectorLabel(const LoadedPlugin& p) {
  DetectorWorld world;
  Violations ignored, v;
  auto a = fittedOnWorld(p, world, ignored);
  if (!a || !a->usesGroundTruth()) return v;
  // Without the label a simulated detector must refuse, not guess.
  Rng rng(1);
  try {
    a->detect(world.input(1, false), rng);
    v.push_back(p.info.name + ": uses ground truth but ran without the label");
  } catch (const Error&) {
  }
  return v;
}


Violations checkDetector(const LoadedPlugin& p) {
  Violations v;
  for (const auto& part : {checkDetectorFit(p), checkDetectorClones(p), checkDetectorLabel(p)})
    v.insert(v.end(), part.begin(), part.end());
  return v;
}

}  // namespace advpr::conformance
