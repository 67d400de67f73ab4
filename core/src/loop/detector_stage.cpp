#include "loop/detector_stage.hpp"

#include "loop/detector_training.hpp"
#include "loop/training_environments.hpp"

#include <advpr/hash.hpp>

#include "base/file_lock.hpp"
#include "plugin/plugin_use.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace advpr {

namespace fs = std::filesystem;

PluginUse modelPerDescriptor(const PluginUse& detector, const std::string& descriptor) {
  PluginUse use = detector;
  if (const auto named = use.params.find("model"); named != use.params.end())
    if (const auto* path = std::get_if<std::string>(&named->second); path && !path->empty()) {
      const fs::path p(*path);
      named->second =  // resolvePluginParams resolves it again: its params changed
          (p.parent_path() / fmt::format("{}--{}{}", p.stem().string(), descriptor, p.extension().string())).string();
    }
  return use;
}

bool onCalibrationTraverse(const RunInputs& in, Split split) {
  return in.hasCalibrationTraverse() && split != Split::Evaluation;
}

// The frames of one split; none when the traverse is too short for it.
std::vector<int> framesOf(const DetectorStageInputs& m, const RunInputs& in, Split split) {
  std::vector<int> out;
  const bool held_out = onCalibrationTraverse(in, split);
  const Dataset& data = held_out ? *in.calibration_dataset : in.data();
  const int frames = static_cast<int>(data.query.size());
  for (int i = 0; i < frames; ++i) {
    // With a calibration traverse its alternate blocks train and tune and every query frame evaluates.
    const bool in_split = in.hasCalibrationTraverse()
                              ? split == Split::Evaluation || (i / m.calibration.block) % 2 == (split == Split::Train ? 0 : 1)
                              : m.calibration.splitOf(i, frames) == split;
    if (in_split) out.push_back(i);
  }
  return out;
}

std::vector<int> splitFrames(const DetectorStageInputs& m, const RunInputs& in, Split split) {
  const std::vector<int> out = framesOf(m, in, split);
  const bool held_out = onCalibrationTraverse(in, split);
  const int frames = static_cast<int>((held_out ? *in.calibration_dataset : in.data()).query.size());
  const char* names[] = {"training", "threshold-tuning", "evaluation"};
  if (out.empty() && m.calibration.folds > 1 && !held_out)  // folds: 500 was blamed on share and block
    fail("{}: the {} split of fold {} of calibration.folds {} is empty for {} query frames (block {}); use at most "
         "frames / (2 x block) folds, or a smaller calibration.block", m.manifest.string(),
         names[static_cast<int>(split)], m.calibration.fold, m.calibration.folds, frames, m.calibration.block);
  if (out.empty())
    fail("{}: the {} split (calibration share {}, block {}) is empty for {} {} frames; change "
         "calibration.share or calibration.block",
         m.manifest.string(), names[static_cast<int>(split)], m.calibration.share, m.calibration.block, frames,
         held_out ? "calibration-traverse" : "query");
  return out;
}

// The training and tuning frames together, in order: the clean calibration queries fit() receives.
std::vector<int> calibrationFrames(const DetectorStageInputs& m, const RunInputs& in) {
  std::vector<int> frames = splitFrames(m, in, Split::Train);
  const auto tune = splitFrames(m, in, Split::Tune);
  frames.insert(frames.end(), tune.begin(), tune.end());
  std::sort(frames.begin(), frames.end());
  return frames;
}

static std::string trainingSplitDescription(const DetectorStageInputs& m) {
  if (m.dataset.hasCalibration())
    return fmt::format("held-out traverse: detectors train on alternate blocks of {} of the calibration traverse ({}) "
                       "and thresholds are chosen on the others; evaluation and the loop use the query traverse, "
                       "which training never sees",
                       m.calibration.block, m.dataset.calibration.images.empty() ? m.dataset.calibration.features.string()
                                                                                 : m.dataset.calibration.images.string());
  const std::string loop = m.calibration.loop_scores_evaluation
                               ? "the loop drives the whole query traverse and scores the evaluated frames only"
                               : "the loop drives and scores the whole query traverse, calibration blocks included "
                                 "(calibration.loop_scores: evaluation, or dataset.calibration, holds them out)";
  if (m.calibration.folds > 1)
    return fmt::format("fold {} of {} over route segments: segment {} of the query traverse evaluates, alternate blocks "
                       "of {} frames of the others train and tune; {}",
                       m.calibration.fold, m.calibration.folds, m.calibration.fold, m.calibration.block, loop);
  return fmt::format("route blocks: share {} of blocks of {} query frames calibrate (alternately train and tune), "
                     "the rest evaluates; {}",
                     m.calibration.share, m.calibration.block, loop);
}

std::string protocolDescription(const DetectorStageInputs& m) {
  const std::string family = m.calibration.held_out_family.empty()
                                 ? std::string()
                                 : fmt::format("; learned detectors train without the {} attacks (held-out family)",
                                               m.calibration.held_out_family);
  std::string trained;
  for (const auto& a : m.calibration.attacks) trained += (trained.empty() ? "" : ", ") + a.label;
  if (!trained.empty()) trained = fmt::format("; learned detectors train on the attacks {} (calibration.attacks)", trained);
  std::string elsewhere;
  for (const auto& e : m.calibration.environments) elsewhere += (elsewhere.empty() ? "" : ", ") + e.filename().string();
  if (!elsewhere.empty())  // this run's calibration split only tunes thresholds (evaluation.thresholds: tuning)
    return fmt::format("trained elsewhere: learned detectors train on the calibration splits of {} "
                       "(calibration.environments), nothing of this data set; here the {} can tune thresholds "
                       "and the query traverse evaluates{}{}",
                       elsewhere, m.dataset.hasCalibration() ? "calibration traverse" : "calibration blocks of the route",
                       family, trained);
  return trainingSplitDescription(m) + family + trained;
}

std::function<std::unique_ptr<Navigator>()> navigatorFactory(const Registry& registry, const PluginUse& use) {
  return [&registry, use] { return build<Navigator>(registry, use); };
}

namespace {

// Fits a method's detector on descriptor d; trains or loads a learned one.
std::shared_ptr<const Detector> fittedDetector(const Registry& registry, const DetectorStageInputs& m, const RunInputs& in,
                                               std::size_t d, const MethodSpec& method, bool force_train,
                                               TrainingEnvironments& environments, std::ostream* log,
                                               fs::path* trained) {
  const PluginUse use =
      m.descriptors > 1 ? modelPerDescriptor(*method.detector, in.descriptors[d].label) : *method.detector;
  const Params params = resolvePluginParams(registry, PluginKind::Detector, use);
  std::shared_ptr<Detector> detector = build<Detector>(registry, use, params);
  fitOnMap(*detector, m, in, d, fmt::format("{}: detector '{}'", method.detector->where, method.detector->plugin));
  auto* learned = dynamic_cast<LearnedDetector*>(detector.get());
  if (learned && !environments.empty()) {  // trained elsewhere: keyed by the environments, wherever `model` points
    const std::string& label = in.descriptors[d].label;
    const std::string key = elsewhereKey(environments, label, use, params);
    const fs::path file = modelPath(m, method.name, label, *learned);
    FileLock lock(fs::path(file).concat(".lock"), "the model " + file.filename().string(), log);
    if (!force_train && LearnedDetector::trainingKeyOf(file) == key) {
      learned->loadModel(file);
      if (log) *log << fmt::format("  {} for {}: trained elsewhere, model {} (up to date)\n", method.name, label, file.string());
    } else {
      trainElsewhere(registry, environments, m, label, method.name, use, *learned, key, file, log);
      if (trained) *trained = file;
    }
  } else if (learned) {
    const std::string key = trainingKey(m, in, d, use, params);
    const fs::path file = modelPath(m, method.name, in.descriptors[d].label, *learned);
    const bool explicit_model = !learned->modelParam().empty();
    std::error_code ec;
    // Shards of one run share its model: one trains, the others wait and load it.
    std::optional<FileLock> lock;
    if (!(explicit_model && fs::exists(file, ec) && !force_train))
      lock.emplace(fs::path(file).concat(".lock"), "the model " + file.filename().string(), log);
    if (explicit_model && fs::exists(file, ec) && !force_train) {
      checkNamedModel(m, in, method.name, file);  // fit() loaded it; used as it is when trained for this run
    } else if (!force_train && LearnedDetector::trainingKeyOf(file) == key) {
      learned->loadModel(file);
      if (log) *log << fmt::format("  {} for {}: trained model {} (up to date)\n", method.name, in.descriptors[d].label, file.string());
    } else {
      trainOne(m, in, d, method.name, *learned, key, file, log);
      if (trained) *trained = file;
    }
  }
  return detector;
}

MethodFactory::Origin originOf(const Registry& registry, PluginKind kind, const PluginUse& use) {
  const LoadedPlugin* p = registry.find(kind, use.plugin);
  return {use.plugin, p ? p->library.string() : "?"};
}

}  // namespace

std::vector<MethodFactory> buildMethods(const Registry& registry, const DetectorStageInputs& m, const RunInputs& in,
                                        std::ostream* log) {
  std::vector<MethodFactory> out;
  TrainingEnvironments environments(registry, m, log);
  for (const auto& method : m.methods) {
    MethodFactory f;
    f.name = method.name;
    f.navigator_origin = originOf(registry, PluginKind::Navigator, method.navigator);
    if (method.detector) {
      f.detector_origin = originOf(registry, PluginKind::Detector, *method.detector);
      f.detector_params = resolvePluginParams(registry, PluginKind::Detector, *method.detector);
    }
    if (method.matcher) f.matcher_origin = originOf(registry, PluginKind::Matcher, *method.matcher);
    if (method.detector)
      for (std::size_t d = 0; d < in.descriptors.size(); ++d)
        f.detectors.push_back(fittedDetector(registry, m, in, d, method, false, environments, log, nullptr));
    build<Navigator>(registry, method.navigator);  // fail early on bad params
    f.navigator = navigatorFactory(registry, method.navigator);
    if (method.defence) {
      if (m.kind == ExperimentKind::DetectorEvaluation)
        fail("{}: detector_evaluation scores the descriptors as listed; put the defence on a descriptor entry "
             "(`defence:` under descriptors) to evaluate detectors behind it", method.defence->where);
      for (const auto& detector : f.detectors)
        if (dynamic_cast<const LearnedDetector*>(detector.get()))
          fail("{}: method '{}' has a learned detector, trained on the undefended descriptors; put the defence on "
               "a descriptor entry instead (`defence:` under descriptors), so the detector trains behind it",
               method.defence->where, method.name);
      f.descriptors = in.method_descriptors.at(static_cast<std::size_t>(&method - m.methods.data())).get();
    }
    if (method.matcher) {
      std::shared_ptr<PlaceMatcher> matcher = build<PlaceMatcher>(registry, *method.matcher);
      matcher->fit(MatcherSetup{&in.data().reference_position, in.data().unit});
      f.matcher = std::move(matcher);
    }
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<fs::path> trainDetectors(const Registry& registry, const DetectorStageInputs& m, const RunInputs& in,
                                     std::ostream* log) {
  std::vector<fs::path> files;
  TrainingEnvironments environments(registry, m, log);
  for (const auto& method : m.methods) {
    if (!method.detector) continue;
    for (std::size_t d = 0; d < in.descriptors.size(); ++d) {
      fs::path trained;
      fittedDetector(registry, m, in, d, method, true, environments, log, &trained);
      if (!trained.empty()) files.push_back(trained);
    }
  }
  if (files.empty())
    fail("{}: no method uses a learned detector (integrity_monitor, image_statistics, ...): nothing to train",
         m.manifest.string());
  return files;
}

}  // namespace advpr
