
#include <advpr/conformance.hpp>

#include "plugin/call_guard.hpp"

#include <advpr/attack.hpp>
#include <advpr/defence.hpp>
#include <advpr/descriptor.hpp>
#include <advpr/detector.hpp>
#include <advpr/error.hpp>
#include <advpr/feature_io.hpp>
#include <advpr/image_io.hpp>
#include <advpr/learned_detector.hpp>
#include <advpr/manifest.hpp>
#include <advpr/navigator.hpp>
#include <advpr/place_matcher.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <cctype>
#include <cstring>
#include <functional>
#include <iostream>
#include <map>
#include <set>

#include <sys/wait.h>
#include <unistd.h>

namespace advpr::conformance {

FeatureMatrix randomMatrix(int rows, int cols, std::uint64_t seed) {
  Rng rng(seed);
  FeatureMatrix m(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m(r, c) = static_cast<float>(rng.uniform(-1, 1));
  return m;
}

cv::Mat randomImage(int rows, int cols, std::uint64_t seed) {
  Rng rng(seed);
  cv::Mat m(rows, cols, CV_8UC3);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols * 3; ++c) m.ptr(r)[c] = static_cast<uchar>(rng.below(256));
  return m;
}

namespace {

bool needsExample(const LoadedPlugin& p) {
  for (const auto& s : p.info.params)
    if (s.is_path && std::get<std::string>(s.default_value).empty() && p.info.example.count(s.name)) return true;
  return false;
}

// The plugin's example parameters (paths expanded) under `given`.
std::map<std::string, ParamValue> withExample(const LoadedPlugin& p, std::map<std::string, ParamValue> given) {
  for (const auto& [k, v] : p.info.example) {
    if (given.count(k)) continue;
    given[k] = v.index() == 3 ? ParamValue(expandEnv(std::get<std::string>(v))) : v;
  }
  return given;
}

std::unique_ptr<PluginBase> make(const LoadedPlugin& p, const std::map<std::string, ParamValue>& given = {}) {
  return p.info.create(Params::resolve(p.info.params, withExample(p, given), "conformance"));
}

template <typename T>
std::unique_ptr<T> makeAs(const LoadedPlugin& p, const std::map<std::string, ParamValue>& given = {}) {
  auto base = make(p, given);
  return takeAs<T>(base);
}

bool sortedUnique(const std::vector<int>& v) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] <= v[i - 1]) return false;
  return true;
}

// Variants to exercise: defaults, and each choice of a string parameter.
std::vector<std::map<std::string, ParamValue>> variants(const LoadedPlugin& p) {
  std::vector<std::map<std::string, ParamValue>> out{{}};
  for (const auto& s : p.info.params)
    for (const auto& c : s.choices) out.push_back({{s.name, c}});
  return out;
}

void checkFeatureAttack(const LoadedPlugin& p, const std::map<std::string, ParamValue>& given, Violations& v) {
  auto attack = makeAs<Attack>(p, given);
  const int dim = 40;
  const FeatureMatrix reference = randomMatrix(12, dim, 1), query = randomMatrix(8, dim, 2);
  const FeatureMatrix reference_copy = reference;
  const bool patch = given.count("placement") && std::get<std::string>(given.at("placement")) == "patch";
  for (double fraction : {0.1, 0.25, 0.5, 1.0}) {
    FeatureAttackContext ctx{reference, query, 5, fraction, -1.f, 1.f};
    FeatureRow q = query.row(5), again = query.row(5);
    Rng rng(77), rng2(77);
    auto locations = attack->attackFeatures(q, ctx, rng);
    auto locations2 = attack->attackFeatures(again, ctx, rng2);
    const std::string tag = fmt::format("{} {} fraction {}", p.info.name, Params::resolve(p.info.params, given, "").canonical(), fraction);
    if (locations != locations2 || q != again) v.push_back(tag + ": not deterministic for one seed");
    const auto expected = static_cast<std::size_t>(std::max<long>(1, std::lround(fraction * dim)));
    if (locations.size() != expected)
      v.push_back(fmt::format("{}: reported {} locations, expected round(fraction*D) = {}", tag, locations.size(), expected));
    if (!sortedUnique(locations)) v.push_back(tag + ": locations not sorted and unique");
    std::set<int> reported(locations.begin(), locations.end());
    for (int i = 0; i < dim; ++i)
      if (!reported.count(i) && q[i] != query(5, i)) v.push_back(fmt::format("{}: changed unreported location {}", tag, i));
    for (int loc : locations)
      if (loc < 0 || loc >= dim) v.push_back(fmt::format("{}: location {} out of range", tag, loc));
    if (patch && !locations.empty() && locations.back() - locations.front() + 1 != static_cast<int>(locations.size()))
      v.push_back(tag + ": patch locations are not contiguous");
    if (reference != reference_copy) v.push_back(tag + ": wrote the reference database");
  }
}

void checkImageAttack(const LoadedPlugin& p, const std::map<std::string, ParamValue>& given, Violations& v) {
  auto attack = makeAs<Attack>(p, given);
  const int rows = 24, cols = 32;
  std::vector<cv::Mat> reference{randomImage(rows, cols, 3), randomImage(rows, cols, 4)};
  std::vector<cv::Mat> query{randomImage(rows, cols, 5), randomImage(rows, cols, 6), randomImage(rows, cols, 7)};
  std::vector<cv::Mat> reference_copy;
  for (const auto& r : reference) reference_copy.push_back(r.clone());
  const bool patch = given.count("placement") && std::get<std::string>(given.at("placement")) == "patch";
  for (double fraction : {0.1, 0.4}) {
    ImageAttackContext ctx{reference, query, 2, fraction};
    int queries = 0;
    if (attack->queriesDescriptor())
      ctx.describe = [&queries](const cv::Mat& image, bool, Rng&) {
        ++queries;  // a 4x4 grey thumbnail: cheap, and it moves with every pixel
        cv::Mat grey, small;
        cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
        cv::resize(grey, small, {4, 4}, 0, 0, cv::INTER_AREA);
        FeatureRow row(16);
        for (int k = 0; k < 16; ++k) row[k] = small.at<uchar>(k / 4, k % 4) / 255.f;
        return row;
      };
    cv::Mat image = query[2].clone();
    Rng rng(5);
    auto locations = attack->attackImage(image, ctx, rng);
    const std::string tag = fmt::format("{} image fraction {}", p.info.name, fraction);
    if (!sortedUnique(locations)) v.push_back(tag + ": pixel locations not sorted and unique");
    std::set<int> reported(locations.begin(), locations.end());
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        if (!reported.count(r * cols + c) && image.at<cv::Vec3b>(r, c) != query[2].at<cv::Vec3b>(r, c))
          v.push_back(fmt::format("{}: changed unreported pixel ({}, {})", tag, r, c));
    const double share = static_cast<double>(locations.size()) / (rows * cols);
    if (std::abs(share - fraction) > 0.05) v.push_back(fmt::format("{}: attacked {:.3f} of pixels, asked {}", tag, share, fraction));
    if (patch && !locations.empty()) {
      int top = rows, bottom = -1, left = cols, right = -1;
      for (int loc : locations) {
        top = std::min(top, loc / cols), bottom = std::max(bottom, loc / cols);
        left = std::min(left, loc % cols), right = std::max(right, loc % cols);
      }
      if ((bottom - top + 1) * (right - left + 1) != static_cast<int>(locations.size()))
        v.push_back(tag + ": patch pixels are not one rectangle");
    }
    for (std::size_t i = 0; i < reference.size(); ++i)
      if (cv::norm(reference[i], reference_copy[i], cv::NORM_INF) != 0) v.push_back(tag + ": wrote a reference image");
    if (attack->queriesDescriptor() && queries == 0) v.push_back(tag + ": says it queries the descriptor but never did");
    cv::Mat again = query[2].clone();
    Rng rng2(5);
    attack->attackImage(again, ctx, rng2);
    if (cv::norm(image, again, cv::NORM_INF) != 0) v.push_back(tag + ": not deterministic for one seed");
  }
}

}  // namespace

std::optional<std::string> missingExampleFile(const LoadedPlugin& p) {
  for (const auto& s : p.info.params) {
    if (!s.is_path) continue;
    const auto params = withExample(p, {});
    auto it = params.find(s.name);
    if (it == params.end()) continue;
    const std::string path = std::get<std::string>(it->second);
    if (!path.empty() && !std::filesystem::exists(path))
      return fmt::format("{}: example file '{}' is absent (set ADVPR_MODELS or provide ../shared)", p.info.name, path);
  }
  return std::nullopt;
}

Violations checkParameters(const LoadedPlugin& p) {
  Violations v;
  try {
    // Defaults must build, except where a required file has no default: then
    // building from defaults must fail with a clear advpr::Error.
    auto plain = p.info.create(Params::resolve(p.info.params, {}, "conformance"));
    if (needsExample(p)) v.push_back(p.info.name + ": built without its required file");
  } catch (const Error& e) {
    if (!needsExample(p)) v.push_back(fmt::format("{}: cannot be built from its declared defaults: {}", p.info.name, e.what()));
  } catch (const std::exception& e) {
    v.push_back(fmt::format("{}: building from defaults threw a non-advpr error: {}", p.info.name, e.what()));
  }
  auto expectRejected = [&](const std::map<std::string, ParamValue>& given, const std::string& what) {
    try {
      make(p, given);
      v.push_back(fmt::format("{}: accepted {}", p.info.name, what));
    } catch (const Error& e) {
      if (std::string(e.what()).empty()) v.push_back(p.info.name + ": rejected " + what + " without a message");
    }
  };
  expectRejected({{"no_such_parameter", 1.0}}, "an unknown parameter");
  for (const auto& s : p.info.params) {
    if (s.min) expectRejected({{s.name, *s.min - 1.0}}, s.name + " below its minimum");
    if (s.max) expectRejected({{s.name, *s.max + 1.0}}, s.name + " above its maximum");
    if (!s.choices.empty()) expectRejected({{s.name, std::string("not-a-choice")}}, s.name + " outside its choices");
    if (s.type != ParamType::String) expectRejected({{s.name, std::string("text")}}, s.name + " with a string value");
  }
  return v;
}

Violations checkAttack(const LoadedPlugin& p) {
  Violations v;
  for (const auto& given : variants(p)) {
    auto attack = makeAs<Attack>(p, given);
    if (!attack) return {p.info.name + ": does not implement advpr::Attack"};
    if (supports(attack->space(), AttackSpace::Feature)) checkFeatureAttack(p, given, v);
    if (supports(attack->space(), AttackSpace::Image)) checkImageAttack(p, given, v);
  }
  return v;
}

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
  DetectorWorld() {
    for (int r = 0; r < kRefs; ++r) positions.push_back(r);
    for (int r = 0; r < kRefs; ++r) images.push_back(randomImage(24, 32, 100 + r));
    // Clean calibration queries: each reference slightly perturbed, as the clean steps below are.
    calibration_queries = reference + 0.05f * randomMatrix(kRefs, kDim, 7);
    calibration_distances.resize(kRefs, kRefs);
    for (int q = 0; q < kRefs; ++q)
      for (int r = 0; r < kRefs; ++r)
        calibration_distances(q, r) = (reference.row(r) - calibration_queries.row(q)).norm();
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
    s.calibration_images = &images;  // stand-ins: the reference images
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

Violations checkDetectorFit(const LoadedPlugin& p) {
  DetectorWorld world;
  Violations v;
  fittedOnWorld(p, world, v);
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

}  // namespace

Violations checkDetector(const LoadedPlugin& p) {
  Violations v;
  for (const auto& part : {checkDetectorFit(p), checkDetectorClones(p), checkDetectorLabel(p)})
    v.insert(v.end(), part.begin(), part.end());
  return v;
}

Violations checkNavigator(const LoadedPlugin& p) {
  auto nav = makeAs<Navigator>(p);
  if (!nav) return {p.info.name + ": does not implement advpr::Navigator"};
  Violations v;
  const NavigatorSetup setup{{"slow", "medium", "fast"}, 2, {1, 2, 3}};
  std::vector<int> first;
  for (int pass = 0; pass < 2; ++pass) {
    nav->reset(setup);
    int state = setup.initial_state;
    std::optional<DetectionReport> last;
    for (int step = 0; step < 300; ++step) {
      NavigatorObservation obs;
      obs.step = step;
      obs.previous_state = state;
      obs.detection = last;
      if (nav->needsZoneOracle()) obs.zone = step / 40;
      Rng rng(step);
      state = nav->decide(obs, rng);
      if (state < 0 || state >= 3) {
        v.push_back(fmt::format("{}: chose undeclared state {} at step {}", p.info.name, state, step));
        return v;
      }
      if (pass == 0) first.push_back(state);
      else if (first[step] != state) v.push_back(fmt::format("{}: not deterministic after reset at step {}", p.info.name, step));
      last = DetectionReport{(step * 7) % 5 < 2, 0.5};
    }
  }
  return v;
}

Violations checkDescriptor(const LoadedPlugin& p) {
  auto desc = makeAs<Descriptor>(p);
  if (!desc) return {p.info.name + ": does not implement advpr::Descriptor"};
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / fmt::format("advpr-conformance-{}", p.info.name);
  fs::create_directories(dir);
  Traverse ref{"reference", {}, {}, {}}, query{"query", {}, {}, {}};
  for (int i = 0; i < 4; ++i) {
    for (auto* t : {&ref, &query}) {
      const fs::path img = dir / fmt::format("{}-{}.png", t->role, i);
      writeImage(img, randomImage(48, 64, i + (t == &ref ? 0 : 10)));
      t->names.push_back(img.stem().string());
      t->images.push_back(img);
    }
  }
  ref.features = dir / "reference.npy";
  query.features = dir / "query.npy";
  writeNpy(ref.features, randomMatrix(4, 24, 1));
  writeNpy(query.features, randomMatrix(4, 24, 2));
  Violations v;
  desc->fit(ref);
  const FeatureMatrix a = desc->describe(query, {}), b = desc->describe(query, {});
  if (a.rows() != 4) v.push_back(fmt::format("{}: {} rows for 4 frames", p.info.name, a.rows()));
  if (a.cols() != desc->dim()) v.push_back(fmt::format("{}: {} columns but dim() = {}", p.info.name, a.cols(), desc->dim()));
  if (!a.allFinite()) v.push_back(p.info.name + ": non-finite features");
  if (a != b) v.push_back(p.info.name + ": describe() is not deterministic");
  // The kernel describes attacked images in batches: a batch must describe
  // each image as it would alone -- up to the rounding of an engine whose
  // kernels block the batch differently (OpenCV DNN, LibTorch: ~1e-7).
  if (const auto* images = dynamic_cast<const ImageDescriptor*>(desc.get())) {
    const std::vector<cv::Mat> batch{randomImage(48, 64, 21), randomImage(48, 64, 22), randomImage(48, 64, 23)};
    const FeatureMatrix together = images->describeImages(batch);
    if (together.rows() != 3) v.push_back(fmt::format("{}: {} rows for a batch of 3 images", p.info.name, together.rows()));
    for (std::size_t j = 0; j < batch.size() && together.rows() == 3; ++j) {
      const FeatureMatrix alone = images->describeImages({batch[j]});
      const auto row = together.row(static_cast<Eigen::Index>(j));
      const double scale = std::max(1.0f, row.cwiseAbs().maxCoeff());
      const double difference = alone.cols() == row.cols() ? (alone.row(0) - row).cwiseAbs().maxCoeff() : INFINITY;
      if (!(difference <= 1e-5 * scale))
        v.push_back(fmt::format("{}: image {} described in a batch of 3 differs from it described alone by {:.3g}",
                                p.info.name, j, difference));
    }
  }
  fs::remove_all(dir);
  return v;
}

Violations checkDefence(const LoadedPlugin& p) {
  Violations v;
  for (const auto& given : variants(p)) {
    auto defence = makeAs<Defence>(p, given);
    if (!defence) return {p.info.name + ": does not implement advpr::Defence"};
    const std::string tag = fmt::format("{} {}", p.info.name, Params::resolve(p.info.params, given, "").canonical());
    if (defence->space() == DefenceSpace::Feature) {
      const FeatureMatrix reference = randomMatrix(30, 12, 3);
      const FeatureMatrix reference_copy = reference;
      defence->fit(reference);
      if (reference != reference_copy) v.push_back(tag + ": fit() wrote the reference");
      for (int k = 0; k < 5; ++k) {
        // Queries partly outside the reference's range, so clipping has work to do.
        FeatureRow a = 2.f * randomMatrix(1, 12, 40 + k), b = a;
        Rng r1(k), r2(k), r3(k + 100);
        defence->transformFeatures(a, r1);
        defence->transformFeatures(b, r2);
        if (a.size() != 12) v.push_back(tag + ": changed the descriptor's length");
        else if (a != b) v.push_back(tag + ": not deterministic for one seed");
        if (!a.allFinite()) v.push_back(tag + ": non-finite output");
        FeatureRow c = 2.f * randomMatrix(1, 12, 40 + k);
        defence->transformFeatures(c, r3);
        if (!defence->isRandom() && c != a) v.push_back(tag + ": says it is not random but depends on the rng");
      }
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const cv::Mat image = randomImage(27, 48, 60 + k), copy = image.clone();
      Rng r1(k), r2(k), r3(k + 100);
      const cv::Mat a = defence->transformImage(image, r1), b = defence->transformImage(image, r2);
      if (cv::norm(image, copy, cv::NORM_INF) != 0) v.push_back(tag + ": wrote the image it was given");
      if (a.size() != image.size() || a.type() != image.type()) {
        v.push_back(fmt::format("{}: turned a 48x27 8UC3 image into {}x{} of type {}", tag, a.cols, a.rows, a.type()));
        continue;
      }
      if (cv::norm(a, b, cv::NORM_INF) != 0) v.push_back(tag + ": not deterministic for one seed");
      const cv::Mat c = defence->transformImage(image, r3);
      if (!defence->isRandom() && cv::norm(a, c, cv::NORM_INF) != 0)
        v.push_back(tag + ": says it is not random but depends on the rng");
      const cv::Mat grey = randomImage(27, 48, 70 + k);
      cv::Mat single;
      cv::cvtColor(grey, single, cv::COLOR_BGR2GRAY);
      const cv::Mat g = defence->transformImage(single, r1);
      if (g.size() != single.size() || g.type() != single.type()) v.push_back(tag + ": does not keep a grey image grey");
    }
  }
  return v;
}

Violations checkMatcher(const LoadedPlugin& p) {
  auto a = makeAs<PlaceMatcher>(p);
  if (!a) return {p.info.name + ": does not implement advpr::PlaceMatcher"};
  Violations v;
  // A route of 200 references; the query drives it at 1 or 2 frames a step,
  // its distance row lowest at the true place under noise, with an odometer
  // that reads 5% long. A matcher must find the place most of the time.
  constexpr int kRefs = 200;
  std::vector<double> positions;
  for (int r = 0; r < kRefs; ++r) positions.push_back(r);
  a->fit(MatcherSetup{&positions, "frames"});
  auto b = a->clone();
  std::vector<float> row(kRefs);
  for (int pass = 0; pass < 2; ++pass) {
    a->reset();
    b->reset();
    int correct = 0, steps = 0;
    for (int frame = 0, step = 0; frame < kRefs; frame += 1 + step % 2, ++step, ++steps) {
      Rng noise(1000 + step);
      for (int r = 0; r < kRefs; ++r) row[r] = static_cast<float>(1.0 + 0.3 * noise.uniform() - (r == frame ? 0.5 : 0.0));
      std::vector<float> sorted(row);
      std::partial_sort(sorted.begin(), sorted.begin() + 2, sorted.end());
      const Match nearest{static_cast<int>(std::min_element(row.begin(), row.end()) - row.begin()), sorted[0], sorted[1]};
      MatcherObservation obs;
      obs.step = step;
      obs.distances = row.data();
      obs.reference_count = kRefs;
      obs.nearest = nearest;
      obs.odometer = 1.05 * frame;
      const PlaceEstimate x = a->observe(obs), y = b->observe(obs);
      if (x.reference < 0 || x.reference >= kRefs) {
        v.push_back(fmt::format("{}: estimated reference {} of {} at step {}", p.info.name, x.reference, kRefs, step));
        return v;
      }
      if (!std::isfinite(x.score) || !std::isfinite(x.second_score))
        v.push_back(fmt::format("{}: non-finite scores at step {}", p.info.name, step));
      if (x.reference != y.reference || x.score != y.score || x.second_score != y.second_score)
        v.push_back(fmt::format("{}: a clone is not deterministic at step {} (pass {})", p.info.name, step, pass));
      correct += std::abs(x.reference - frame) <= 1;
    }
    if (correct < 0.8 * steps)
      v.push_back(fmt::format("{}: found the place at {} of {} steps of a clean route", p.info.name, correct, steps));
  }
  return v;
}

namespace {

// Runs `check` in a child process, so that a crash (a signal) or an escaping
// exception fails that check alone and the others still run.
Violations isolated(const LoadedPlugin& p, const char* check, const std::function<Violations()>& fn) {
  int fds[2];
  if (pipe(fds) != 0) return fn();  // no pipe: run in-process
  std::cout.flush();
  std::cerr.flush();
  const pid_t child = fork();
  if (child < 0) {
    close(fds[0]);
    close(fds[1]);
    return fn();
  }
  if (child == 0) {
    close(fds[0]);
    // A fatal signal in the check names the plugin (the crash handlers print it) before the parent reports it.
    const std::string library = p.library.string();
    PluginCall call;
    call.kind = toString(p.info.kind);
    call.plugin = p.info.name.c_str();
    call.library = library.c_str();
    call.what = "conformance checks";
    PluginCallScope scope(call);
    std::string out;
    try {
      for (const auto& line : fn()) out += line + "\n";
    } catch (const std::exception& e) {
      out += fmt::format("{}: the {} check threw: {}\n", p.info.name, check, e.what());
    }
    for (std::size_t at = 0; at < out.size();) {
      const ssize_t n = write(fds[1], out.data() + at, out.size() - at);
      if (n <= 0) break;
      at += static_cast<std::size_t>(n);
    }
    close(fds[1]);
    _exit(0);
  }
  close(fds[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  Violations v;
  for (std::size_t begin = 0, end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1)
    v.push_back(text.substr(begin, end - begin));
  if (WIFSIGNALED(status))
    v.push_back(fmt::format("{}: the {} check crashed ({}) in {}", p.info.name, check, strsignal(WTERMSIG(status)),
                            p.library.string()));
  else if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
    v.push_back(fmt::format("{}: the {} check exited with status {}", p.info.name, check, WEXITSTATUS(status)));
  return v;
}

// One line per violated property: messages that differ only in their numbers
// (the step, the pass) are one property, printed once with how often it held.
Violations grouped(const Violations& all) {
  std::vector<std::string> shapes;
  std::map<std::string, std::pair<std::string, int>> first_and_count;
  for (const auto& line : all) {
    std::string shape;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (!std::isdigit(static_cast<unsigned char>(line[i]))) shape += line[i];
      else if (shape.empty() || shape.back() != '#') shape += '#';
    }
    auto [it, added] = first_and_count.try_emplace(shape, line, 0);
    if (added) shapes.push_back(shape);
    ++it->second.second;
  }
  Violations out;
  for (const auto& shape : shapes) {
    const auto& [line, count] = first_and_count[shape];
    out.push_back(count == 1 ? line : fmt::format("{} -- {} times in all", line, count));
  }
  return out;
}

}  // namespace

Violations checkPlugin(const LoadedPlugin& p) {
  Violations v = isolated(p, "parameters", [&] { return checkParameters(p); });
  if (p.info.kind == PluginKind::Detector) {
    // Each of a detector's checks on its own: one that crashes in detect() is still checked for the rest.
    for (const auto& part : {isolated(p, "detector fit", [&] { return checkDetectorFit(p); }),
                             isolated(p, "detector clone-determinism", [&] { return checkDetectorClones(p); }),
                             isolated(p, "detector ground-truth", [&] { return checkDetectorLabel(p); })})
      v.insert(v.end(), part.begin(), part.end());
    return grouped(v);
  }
  const Violations kind = isolated(p, toString(p.info.kind), [&]() -> Violations {
    switch (p.info.kind) {
      case PluginKind::Attack: return checkAttack(p);
      case PluginKind::Detector: return checkDetector(p);
      case PluginKind::Navigator: return checkNavigator(p);
      case PluginKind::Descriptor: return checkDescriptor(p);
      case PluginKind::Defence: return checkDefence(p);
      case PluginKind::Matcher: return checkMatcher(p);
    }
    return {};
  });
  v.insert(v.end(), kind.begin(), kind.end());
  return grouped(v);
}

}  // namespace advpr::conformance
