// Base for detectors that learn: a plugin turns each DetectionInput into a
// feature vector; the kernel trains a binary classifier (OpenCV ml) on
// clean and attacked examples from the calibration split (`advpr
// train-detector`, or automatically before a run) and saves it as a model
// file that records its training data and seed. detect() standardises the
// features, asks the classifier for P(attacked) and flags above `threshold`.
//
// Parameters every learned detector declares (learnedDetectorParams()):
// `model` (path; empty = train into <output>/detectors/), `classifier`
// (logistic_regression | random_trees), `threshold` (probability).
#pragma once
#include <advpr/detector.hpp>
#include <advpr/params.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace advpr {

class BinaryClassifier;  // defined in the kernel; shared read-only by clones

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
