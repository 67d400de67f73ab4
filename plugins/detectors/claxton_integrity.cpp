// Claxton et al.'s integrity monitor ("Improving visual place recognition
// based robot navigation by verifying localization estimates", RA-L 2024),
// as the authors publish it (QVPR/aarapsiproject): 48 statistical features
// (statistical_features.hpp) of each of four vectors -- the distance row D
// from the query to every reference, the query descriptor Q, the matched
// reference's descriptor R and their difference V = R - Q -- 192 inputs,
// standardised, into the published MLP (integrity_mlp.hpp), trained to flag
// a match outside the tolerance whatever made it wrong
// (TrainingTarget::WrongMatch). `vectors` picks a subset for ablations;
// `classifier` may also be one of OpenCV ml's on the same features.
// `accept_after` > 1 is the paper's history-based verification.
#include <advpr/error.hpp>
#include <advpr/learned_detector.hpp>

#include "history_verification.hpp"
#include "integrity_mlp.hpp"
#include "name_list.hpp"
#include "statistical_features.hpp"

#include <algorithm>
#include <array>

namespace advpr {
namespace {

const std::vector<std::string> kVectors{"D", "Q", "R", "V"};

std::vector<std::string> parseVectors(const std::string& text) {
  return parseNameList(text, kVectors, "vectors", "D (distances), Q (query), R (matched reference), V (R - Q)");
}

class ClaxtonIntegrity : public ClonableDetector<ClaxtonIntegrity, LearnedDetector> {
 public:
  explicit ClaxtonIntegrity(const Params& p)
      : ClonableDetector(p), vectors_(parseVectors(p.getString("vectors"))), history_(p.get<int>("accept_after")) {
    mlp_.width = p.get<int>("width");
    mlp_.epochs = p.get<int>("epochs");
    mlp_.batch_size = p.get<int>("batch_size");
    mlp_.learning_rate = p.getDouble("learning_rate");
    mlp_.dropout = p.getDouble("dropout");
    mlp_.cautiousness = p.getDouble("cautiousness");
  }

  TrainingTarget trainingTarget() const override { return TrainingTarget::WrongMatch; }
  std::unique_ptr<OwnClassifier> ownClassifier(const std::string& kind) const override {
    return kind == "mlp" ? std::make_unique<IntegrityMlp>(mlp_) : nullptr;
  }
  void reset() override { history_.reset(); }
  DetectionReport detect(const DetectionInput& input, Rng& rng) override {
    DetectionReport report = LearnedDetector::detect(input, rng);
    report.attacked = history_.flag(report.attacked);
    return report;
  }

  std::vector<std::string> featureNames() const override {
    std::vector<std::string> names;
    for (const auto& v : vectors_)
      for (const auto& f : claxton::featureNames()) names.push_back(v + "." + f);
    return names;
  }
  // The map's descriptors, and each one's features: R's 48 are a function of the matched reference alone.
  void fitFeatures(const DetectorSetup& setup) override {
    if (!setup.reference) return;
    reference_ = std::make_shared<const FeatureMatrix>(*setup.reference);
    auto features = std::make_shared<std::vector<std::array<double, claxton::kFeatureCount>>>();
    if (std::find(vectors_.begin(), vectors_.end(), "R") != vectors_.end())
      for (Eigen::Index r = 0; r < reference_->rows(); ++r)
        features->push_back(claxton::statisticalFeatures(reference_->row(r).data(), static_cast<int>(reference_->cols())));
    reference_features_ = std::move(features);
  }

  std::vector<float> features(const DetectionInput& in) const override {
    if (!in.distances || in.reference_count < 1) fail("claxton_integrity needs the distance row (needsDistances)");
    if (!in.query || in.dim < 1) fail("claxton_integrity needs the query descriptor");
    std::vector<float> out;
    out.reserve(vectors_.size() * claxton::kFeatureCount);
    auto appendValues = [&](const std::array<double, claxton::kFeatureCount>& values) {
      for (double c : values) out.push_back(static_cast<float>(c));
    };
    auto append = [&](const float* x, int n) { appendValues(claxton::statisticalFeatures(x, n)); };
    std::vector<float> difference;
    for (const auto& v : vectors_) {
      if (v == "D") {
        append(in.distances, in.reference_count);
        continue;
      }
      if (v == "Q") {
        append(in.query, in.dim);
        continue;
      }
      const float* r = matchedReference(in);
      if (v == "R") {
        appendValues(reference_features_->at(static_cast<std::size_t>(in.matched_reference)));
        continue;
      }
      difference.resize(static_cast<std::size_t>(in.dim));
      for (int k = 0; k < in.dim; ++k) difference[static_cast<std::size_t>(k)] = r[k] - in.query[k];
      append(difference.data(), in.dim);
    }
    return out;
  }

 private:
  const float* matchedReference(const DetectionInput& in) const {
    if (!reference_) fail("claxton_integrity: R and V need the map's descriptors (fit first)");
    if (in.matched_reference < 0 || in.matched_reference >= reference_->rows() || reference_->cols() != in.dim)
      fail("claxton_integrity: matched reference {} of a {}x{} map does not fit a {}-d query", in.matched_reference,
           reference_->rows(), reference_->cols(), in.dim);
    return reference_->row(in.matched_reference).data();
  }

  std::vector<std::string> vectors_;
  IntegrityMlpSettings mlp_;
  AcceptanceRun history_;
  std::shared_ptr<const FeatureMatrix> reference_;  // the map, shared read-only by clones
  std::shared_ptr<const std::vector<std::array<double, claxton::kFeatureCount>>> reference_features_;
};

std::vector<ParamSpec> specs() {
  auto s = learnedDetectorParams();
  for (auto& spec : s)
    if (spec.name == "classifier") {
      spec.choices.push_back("mlp");
      spec.default_value = std::string("mlp");  // the paper's network
      spec.doc = "mlp (the paper's network, LibTorch), or an OpenCV ml classifier on the same features";
    }
  const IntegrityMlpSettings d;
  s.push_back(stringParam("vectors", "D,Q,R,V", {}, "comma-separated: D (distance row), Q (query), R (matched "
                                                     "reference), V (R - Q); 48 features each"));
  s.push_back(intParam("width", d.width, 1, 4096, "neurons in each of the MLP's four hidden layers"));
  s.push_back(intParam("epochs", d.epochs, 1, 100000, "passes over the training examples"));
  s.push_back(intParam("batch_size", d.batch_size, 1, 1000000, "examples per Adam step"));
  s.push_back(doubleParam("learning_rate", d.learning_rate, 1e-12, 10, "Adam's learning rate"));
  s.push_back(doubleParam("dropout", d.dropout, 0, 0.95, "dropout probability between layers (training only)"));
  s.push_back(doubleParam("cautiousness", d.cautiousness, 1e-6, 1e6,
                          "loss weight alpha of a wrong-match example (> 1: a cautious monitor)"));
  s.push_back(acceptAfterParam());
  return s;
}

}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::ClaxtonIntegrity>("claxton_integrity",
      "Claxton et al. 2024 integrity monitor: 48 statistics of D, Q, R, V -> MLP (LibTorch), flags wrong matches",
      advpr::specs());
}
