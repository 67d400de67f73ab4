// Base for detectors that learn: a plugin turns each DetectionInput into a
// feature vector; the kernel trains a binary classifier (OpenCV ml) on
// clean and attacked examples from the calibration split (`advpr
// train-detector`, or automatically before a run) and saves it as a model
// file that records its training data and seed. detect() standardises the
// features, asks the classifier for P(attacked) and flags above `threshold`.
//
// Parameters every learned detector declares (learnedDetectorParams()):
// `model` (path; empty = train into <output>/detectors/), `classifier`
// (logistic_regression | random_trees | svm_rbf, or one the detector brings:
// ownClassifier), `threshold` (probability).
#pragma once
#include <advpr/detector.hpp>
#include <advpr/params.hpp>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace advpr {

class BinaryClassifier;  // defined in the kernel; shared read-only by clones

// A classifier a detector brings itself, for a model OpenCV ml does not have
// (Claxton et al. 2024's MLP). It sees standardised rows (the kernel fits the
// standardisation); what it learns it hands back as named matrices, which
// the kernel writes into the model file, reads back and checks finite
// before setState(). probability() is called from many clones at once: it
// may not change the object.
class OwnClassifier {
 public:
  using State = std::vector<std::pair<std::string, FeatureMatrix>>;
  virtual ~OwnClassifier() = default;
  // Labels 1 = flag; deterministic for a seed.
  virtual void train(const FeatureMatrix& rows, const std::vector<int>& labels, std::uint64_t seed) = 0;
  virtual double probability(const float* row, int features) const = 0;  // P(flag) in [0, 1]
  virtual State state() const = 0;
  // Refuses (fail, saying what is wrong) a state of the wrong names or shapes for `features` inputs.
  virtual void setState(const State& state, int features) = 0;
};

std::vector<ParamSpec> learnedDetectorParams();

class LearnedDetector : public Detector {
 public:
  explicit LearnedDetector(const Params& params);
  ~LearnedDetector() override;
  LearnedDetector(const LearnedDetector&);

  // The classifier's input for one step; always featureNames().size() finite values.
  virtual std::vector<float> features(const DetectionInput& input) const = 0;
  virtual std::vector<std::string> featureNames() const = 0;
  // What the classifier learns to flag from the calibration examples: an
  // attacked query (advpr's attack detectors), or a match outside the
  // tolerance whatever caused it (the integrity monitors of Carson et al.
  // 2022 and Claxton et al. 2024, which judge the localisation itself).
  enum class TrainingTarget { Attacked, WrongMatch };
  virtual TrainingTarget trainingTarget() const { return TrainingTarget::Attacked; }
  // A fresh classifier of `kind` when the detector brings one (its spec then
  // lists `kind` among `classifier`'s choices); null: OpenCV ml's.
  virtual std::unique_ptr<OwnClassifier> ownClassifier(const std::string& kind) const {
    (void)kind;
    return nullptr;
  }

  DetectionReport detect(const DetectionInput& input, Rng& rng) override;
  // Fits the features (fitFeatures) and loads `model` when that file exists.
  void fit(const DetectorSetup& setup) final;
  // What the features need from the map (reference statistics, say).
  virtual void fitFeatures(const DetectorSetup&) {}

  // Trains on rows of `examples` (labels 1 = attacked) and writes the model
  // file atomically; `provenance` (what data, which seed, which key) is stored
  // under `training` in the file.
  using Provenance = std::vector<std::pair<std::string, std::string>>;
  void train(const FeatureMatrix& examples, const std::vector<int>& labels, std::uint64_t seed,
             const Provenance& provenance, const std::filesystem::path& out);
  // A model trained in other environments keeps its probabilities on their
  // clean threshold-tuning queries (thresholds from elsewhere); this writes
  // the trained model to `out` again with them.
  void storeEnvironmentTuningScores(const std::vector<double>& scores, const std::filesystem::path& out);
  const std::vector<double>& environmentTuningScores() const;  // empty: none stored
  // Refuses, naming the file, a model that is unreadable, holds non-finite
  // values, or was trained for another classifier, features, descriptor
  // (label, dimension) or data set than this detector is used for.
  void loadModel(const std::filesystem::path& file);
  bool hasModel() const { return classifier_ != nullptr; }
  // The provenance entry `key` stored in a model file ("" when absent or unreadable).
  static std::string trainingKeyOf(const std::filesystem::path& file);
  // Every provenance entry of a model file (empty when absent or unreadable).
  static Provenance provenanceOf(const std::filesystem::path& file);
  const std::string& modelParam() const { return model_param_; }
  const std::string& classifierKind() const { return classifier_kind_; }
  double probability(const DetectionInput& input) const;
  // The same for a feature vector features() made (on another map, say).
  double probabilityOfFeatures(const std::vector<float>& features) const;
  // The model's provenance (as train() was given it, or as its file holds it); empty without a model.
  const Provenance& provenance() const;

 private:
  std::string model_param_, classifier_kind_;
  double threshold_;
  // What fit() said this detector is used for: a model trained for anything
  // else is refused (empty before fit: nothing to check against).
  std::string used_descriptor_, used_dataset_;
  long long used_dim_ = -1;
  std::shared_ptr<const BinaryClassifier> classifier_;
};

}  // namespace advpr
