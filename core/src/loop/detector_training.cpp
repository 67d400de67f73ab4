#include "loop/detector_training.hpp"

#include <advpr/hash.hpp>
#include <advpr/version.hpp>

#include "loop/stream_keys.hpp"

#include <algorithm>

namespace advpr {

namespace fs = std::filesystem;

namespace {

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

}  // namespace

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


namespace {

// One clean and one attacked example per training frame and pass, labelled
// with what the detector learns to flag (LearnedDetector::trainingTarget):
// the attacked one, or -- an integrity monitor -- each whose match lies
// outside the tolerance, clean or attacked. The label never reaches the features.
void addTrainingExamples(const DetectorStageInputs& m, ExampleBuilder& builder, const std::vector<int>& frames,
                         const std::vector<AttackEntry>& attacks, const LearnedDetector& learned, TrainingRows& out) {
  const bool wrong_match = learned.trainingTarget() == LearnedDetector::TrainingTarget::WrongMatch;
  auto add = [&](int i, const AttackEntry* attack, double fraction, Rng& rng) {
    DetectionInput x = builder.build(i, attack, fraction, rng, wrong_match);
    out.labels.push_back(wrong_match ? !x.match_correct.value() : attack != nullptr);
    x.attacked.reset();
    x.match_correct.reset();
    out.rows.push_back(learned.features(x));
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

}  // namespace

FeatureMatrix TrainingRows::matrix(const std::string& method, std::size_t features) const {
  FeatureMatrix x(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(features));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != features)
      fail("detector of method '{}' returned {} features, it declares {}", method, rows[r].size(), features);
    for (std::size_t k = 0; k < features; ++k) x(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = rows[r][k];
  }
  return x;
}

TrainingRows trainingRows(const DetectorStageInputs& m, const RunInputs& in, std::size_t d, const std::string& method,
                          const LearnedDetector& learned, std::vector<int>* frames_out, std::string* attacks_out) {
  ExampleBuilder builder(m.examples, in, d, Split::Train);
  const auto frames = splitFrames(m, in, Split::Train);
  // The attacks it trains on: the oblivious ones (a defender does not know the attack that adapts to it), all but the held-out family.
  std::vector<AttackEntry> training_attacks;
  for (const auto& a : in.training_attacks.empty() ? in.attacks : in.training_attacks)
    if (a.plugin != m.calibration.held_out_family && !a.attack->detectorAware()) training_attacks.push_back(a);
  if (training_attacks.empty())
    fail("{}: method '{}': its learned detector has no oblivious attack to train on; list one beside the "
         "detector-aware ones", m.manifest.string(), method);
  TrainingRows out;
  addTrainingExamples(m, builder, frames, training_attacks, learned, out);
  if (frames_out) *frames_out = frames;
  if (attacks_out)
    for (const auto& a : training_attacks) *attacks_out += (attacks_out->empty() ? "" : ",") + a.label;
  return out;
}

void trainOne(const DetectorStageInputs& m, const RunInputs& in, std::size_t d, const std::string& method,
              LearnedDetector& learned, const std::string& key, const fs::path& out, std::ostream* log) {
  std::vector<int> frames;
  std::string attacks;
  const TrainingRows rows = trainingRows(m, in, d, method, learned, &frames, &attacks);
  const auto names = learned.featureNames();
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
  learned.train(rows.matrix(method, names.size()), rows.labels, m.seed, provenance, out);
  if (log) {
    const auto flagged = std::count(rows.labels.begin(), rows.labels.end(), 1);
    const bool wrong = learned.trainingTarget() == LearnedDetector::TrainingTarget::WrongMatch;
    *log << fmt::format("  trained {} for {} on {} calibration examples ({} {}) -> {}\n", method,
                        in.descriptors[d].label, rows.labels.size(), flagged, wrong ? "wrong matches" : "attacked",
                        out.string());
  }
}

namespace {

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


}  // namespace

void fitOnMap(Detector& detector, const DetectorStageInputs& m, const RunInputs& in, std::size_t d,
              const std::string& where) {
  if (detector.needsImages() && !in.images)
    fail("{}: the detector looks at query images, so it needs attacks.space: image", where);
  DetectorSetup setup = detectorSetup(in.descriptors[d], in.imageData(), in.data().reference_position, in.data().unit);
  setup.dataset = in.data().name;
  setup.trained_elsewhere = !m.calibration.environments.empty();
  const CalibrationArrays calibration = calibrationArrays(m, in, d, detector.needsDistances());
  setup.calibration_queries = &calibration.queries;
  setup.calibration_distances = &calibration.distances;
  setup.calibration_tune = &calibration.tune;
  // In image space the same frames' images, for detectors that calibrate on pixels.
  std::vector<cv::Mat> calibration_images;
  const ImageData* images = in.hasCalibrationTraverse() ? (in.calibration_images ? &*in.calibration_images : nullptr)
                                                        : in.imageData();
  if (images && detector.needsImages()) {
    for (int f : calibrationFrames(m, in)) calibration_images.push_back(images->query.at(static_cast<std::size_t>(f)));
    setup.calibration_images = &calibration_images;
  }
  detector.fit(setup);
}

}  // namespace advpr
