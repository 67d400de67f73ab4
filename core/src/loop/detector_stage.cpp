#include "loop/detector_stage.hpp"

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
static std::vector<int> framesOf(const DetectorStageInputs& m, const RunInputs& in, Split split) {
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
static std::vector<int> calibrationFrames(const DetectorStageInputs& m, const RunInputs& in) {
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
  return trainingSplitDescription(m) + family + trained;
}

std::function<std::unique_ptr<Navigator>()> navigatorFactory(const Registry& registry, const PluginUse& use) {
  return [&registry, use] { return build<Navigator>(registry, use); };
}

namespace {

// What a learned detector's model depends on: if any of it changes, retrain.
std::string trainingKey(const DetectorStageInputs& m, const RunInputs& in, std::size_t d, const PluginUse& use,
                        const Params& params) {
  Hasher h;
  h.add(in.records[d].reference_features.string()).add(in.records[d].query_features.string());
  if (in.hasCalibrationTraverse()) h.add(in.calibration_records.at(d).query_features.string());
  h.add(use.plugin).add(params.canonical()).add(toString(m.attacks.space)).add(protocolDescription(m));
  const bool own = !m.calibration.attacks.empty();  // calibration.attacks, else the loop's
  for (const auto& a : own ? m.calibration.attacks : m.attacks.list) {
    h.add(a.plugin).add(a.label);
    for (const auto& [k, v] : a.params) h.add(k).add(toString(v));
  }
  if (own) h.add("calibration.attacks");
  h.add(fmt::format("{}|{}|{}|{}|{}|{}|{}|{}", m.attacks.fraction_min, m.attacks.fraction_max, m.calibration.share,
                    m.calibration.block, m.calibration.passes, m.seed, kAbiVersion, m.calibration.held_out_family));
  return h.hex();
}

// Where a learned detector's training data comes from: the traverse (its
// files) and its content hash, which a model file records and a named model
// must match.
std::pair<std::string, std::string> calibrationSource(const DetectorStageInputs& m, const RunInputs& in) {
  auto files = [](const TraverseSpec& t) {
    return !t.features.empty() ? t.features.string() : (t.images / t.glob).string();
  };
  if (in.hasCalibrationTraverse()) return {files(m.dataset.calibration), in.calibration_hashes.query};
  return {"calibration blocks of the query traverse " + files(m.dataset.query), in.hashes.query};
}

// A model the manifest names was trained somewhere: refused unless under the
// run's protocol on the run's calibration data, so the report never states a
// protocol its detector did not keep.
void checkNamedModel(const DetectorStageInputs& m, const RunInputs& in, const std::string& method, const fs::path& file) {
  const auto [source, content] = calibrationSource(m, in);
  const std::string protocol = protocolDescription(m);
  std::string model_protocol, model_content, model_source;
  for (const auto& [k, v] : LearnedDetector::provenanceOf(file)) {
    if (k == "protocol") model_protocol = v;
    if (k == "calibration_content") model_content = v;
    if (k == "calibration_traverse") model_source = v;
  }
  if (model_protocol == protocol && model_content == content) return;
  fail("{}: method '{}' names the model {}, trained under another protocol or on other data than this run's.\n"
       "  the model: {} on {} (content {})\n  this run:  {} on {} (content {})\n"
       "Train it for this run (advpr train-detector {}, or leave out `model:` and advpr run trains it), or run the "
       "manifest the model was trained for",
       m.manifest.string(), method, file.string(), model_protocol.empty() ? "(no protocol recorded)" : model_protocol,
       model_source.empty() ? "(no calibration traverse recorded)" : model_source,
       model_content.empty() ? "?" : model_content, protocol, source, content, m.manifest.string());
}

fs::path modelPath(const DetectorStageInputs& m, const std::string& method, const std::string& descriptor,
                   const LearnedDetector& learned) {
  if (!learned.modelParam().empty()) return learned.modelParam();
  return m.output / "detectors" / fmt::format("{}--{}.yml", method, descriptor);
}

// One clean and one attacked example per training frame and pass, labelled
// with what the detector learns to flag (LearnedDetector::trainingTarget):
// the attacked one, or -- an integrity monitor -- each whose match lies
// outside the tolerance, clean or attacked. The label never reaches the features.
void addTrainingExamples(const DetectorStageInputs& m, ExampleBuilder& builder, const std::vector<int>& frames,
                         const std::vector<AttackEntry>& attacks, const LearnedDetector& learned,
                         std::vector<std::vector<float>>& rows, std::vector<int>& labels) {
  const bool wrong_match = learned.trainingTarget() == LearnedDetector::TrainingTarget::WrongMatch;
  auto add = [&](int i, const AttackEntry* attack, double fraction, Rng& rng) {
    DetectionInput x = builder.build(i, attack, fraction, rng, wrong_match);
    labels.push_back(wrong_match ? !x.match_correct.value() : attack != nullptr);
    x.attacked.reset();
    x.match_correct.reset();
    rows.push_back(learned.features(x));
  };
  for (int i : frames)
    for (int pass = 0; pass < m.calibration.passes; ++pass) {
      Rng rng = Rng::forEvent(m.seed, pass, kStreamCalibration, i);
      add(i, nullptr, 0.0, rng);
      const auto& attack = attacks[rng.below(attacks.size())];
      const double fraction = rng.uniform(m.attacks.fraction_min, m.attacks.fraction_max);
      add(i, &attack, fraction, rng);
    }
}

void trainOne(const DetectorStageInputs& m, const RunInputs& in, std::size_t d, const std::string& method,
              LearnedDetector& learned, const std::string& key, const fs::path& out, std::ostream* log) {
  ExampleBuilder builder(m.examples, in, d, Split::Train);
  const auto frames = splitFrames(m, in, Split::Train);
  // The attacks it trains on: the oblivious ones (a defender does not know the attack that adapts to it), all but the held-out family.
  std::vector<AttackEntry> training_attacks;
  for (const auto& a : in.training_attacks.empty() ? in.attacks : in.training_attacks)
    if (a.plugin != m.calibration.held_out_family && !a.attack->detectorAware()) training_attacks.push_back(a);
  if (training_attacks.empty())
    fail("method '{}': its learned detector has no oblivious attack to train on; list one beside the detector-aware ones",
         method);
  std::vector<std::vector<float>> rows;
  std::vector<int> labels;
  const auto names = learned.featureNames();
  addTrainingExamples(m, builder, frames, training_attacks, learned, rows, labels);
  FeatureMatrix x(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(names.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != names.size())
      fail("detector of method '{}' returned {} features, it declares {}", method, rows[r].size(), names.size());
    for (std::size_t k = 0; k < names.size(); ++k) x(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = rows[r][k];
  }
  std::string attacks;
  for (const auto& a : training_attacks) attacks += (attacks.empty() ? "" : ",") + a.label;
  const auto source = calibrationSource(m, in);
  const LearnedDetector::Provenance provenance{
      {"key", key},
      {"manifest", m.manifest.string()},
      {"method", method},
      {"dataset", in.data().name},
      {"descriptor", in.descriptors[d].label},
      {"descriptor_dim", std::to_string(in.descriptors[d].reference.cols())},
      {"classifier", learned.classifierKind()},
      {"features", fmt::format("{}", fmt::join(names, " "))},
      {"protocol", protocolDescription(m)},
      {"reference_features", in.records[d].reference_features.string()},
      {"query_features", in.records[d].query_features.string()},
      {"calibration", fmt::format("{} ({} training frames)", protocolDescription(m), frames.size())},
      {"calibration_frames", fmt::format("{}", fmt::join(frames, " "))},
      {"calibration_traverse", source.first},
      {"calibration_content", source.second},
      {"attacks", attacks},
      {"attack_space", toString(m.attacks.space)},
      {"fraction", fmt::format("{} to {}", m.attacks.fraction_min, m.attacks.fraction_max)},
      {"passes", std::to_string(m.calibration.passes)},
      {"advpr_version", std::string(kVersion)}};
  learned.train(x, labels, m.seed, provenance, out);
  if (log)
    *log << fmt::format("  trained {} for {} on {} calibration examples ({} attacked) -> {}\n", method,
                        in.descriptors[d].label, labels.size(), labels.size() / 2, out.string());
}

// Clean calibration queries (the training and tuning splits, each row marked) with their distance rows:
// the same arrays for every detector, as check-plugin hands them (a detector that reads no distance rows
// at each step got none in a run and a full matrix in check-plugin).
struct CalibrationArrays {
  FeatureMatrix queries, distances;
  std::vector<std::uint8_t> tune;
};
// `required`: a split too short for the detector is an error naming it (a detector that reads distance
// rows calibrates on them); else it gets what there is (a route too short to calibrate on runs).
CalibrationArrays calibrationArrays(const DetectorStageInputs& m, const RunInputs& in, std::size_t d, bool required) {
  const DescriptorData& desc = in.hasCalibrationTraverse() ? in.calibration_descriptors[d] : in.descriptors[d];
  const auto split = [&](Split which) { return required ? splitFrames(m, in, which) : framesOf(m, in, which); };
  std::vector<int> frames = split(Split::Train);  // training first: its emptiness is the one named
  const std::vector<int> tune = split(Split::Tune);
  frames.insert(frames.end(), tune.begin(), tune.end());
  std::sort(frames.begin(), frames.end());
  CalibrationArrays out;
  out.queries.resize(static_cast<Eigen::Index>(frames.size()), desc.query.cols());
  out.distances.resize(static_cast<Eigen::Index>(frames.size()), desc.reference.rows());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto r = static_cast<Eigen::Index>(k);
    out.queries.row(r) = desc.query.row(frames[k]);
    out.distances.row(r) = Eigen::Map<const FeatureRow>(desc.index->cleanDistances(frames[k]), desc.reference.rows());
    out.tune.push_back(std::binary_search(tune.begin(), tune.end(), frames[k]) ? 1 : 0);
  }
  return out;
}

// Fits a method's detector on descriptor d; trains or loads a learned one.
std::shared_ptr<const Detector> fittedDetector(const Registry& registry, const DetectorStageInputs& m, const RunInputs& in,
                                               std::size_t d, const MethodSpec& method, bool force_train,
                                               std::ostream* log, fs::path* trained) {
  const PluginUse use =
      m.descriptors > 1 ? modelPerDescriptor(*method.detector, in.descriptors[d].label) : *method.detector;
  const Params params = resolvePluginParams(registry, PluginKind::Detector, use);
  std::shared_ptr<Detector> detector = build<Detector>(registry, use, params);
  if (detector->needsImages() && !in.images)
    fail("{}: detector '{}' looks at query images, so it needs attacks.space: image", method.detector->where,
         method.detector->plugin);
  DetectorSetup setup = detectorSetup(in.descriptors[d], in.imageData(), in.data().reference_position, in.data().unit);
  setup.dataset = in.data().name;
  const CalibrationArrays calibration = calibrationArrays(m, in, d, detector->needsDistances());
  setup.calibration_queries = &calibration.queries;
  setup.calibration_distances = &calibration.distances;
  setup.calibration_tune = &calibration.tune;
  // In image space the same frames' images, for detectors that calibrate on pixels.
  std::vector<cv::Mat> calibration_images;
  const ImageData* images = in.hasCalibrationTraverse() ? (in.calibration_images ? &*in.calibration_images : nullptr)
                                                        : in.imageData();
  if (images && detector->needsImages()) {
    const std::vector<int> frames = calibrationFrames(m, in);
    for (int f : frames) calibration_images.push_back(images->query.at(static_cast<std::size_t>(f)));
    setup.calibration_images = &calibration_images;
  }
  detector->fit(setup);
  if (auto* learned = dynamic_cast<LearnedDetector*>(detector.get())) {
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
        f.detectors.push_back(fittedDetector(registry, m, in, d, method, false, log, nullptr));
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
  for (const auto& method : m.methods) {
    if (!method.detector) continue;
    for (std::size_t d = 0; d < in.descriptors.size(); ++d) {
      fs::path trained;
      fittedDetector(registry, m, in, d, method, true, log, &trained);
      if (!trained.empty()) files.push_back(trained);
    }
  }
  if (files.empty())
    fail("{}: no method uses a learned detector (integrity_monitor, image_statistics, ...): nothing to train",
         m.manifest.string());
  return files;
}

}  // namespace advpr
