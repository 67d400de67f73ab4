#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/learned_detector.hpp>

#include "api/model_checks.hpp"
#include "api/platt_scaling.hpp"

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <cmath>

namespace advpr {

namespace fs = std::filesystem;

// Standardisation (mean/scale from the training rows) + an OpenCV ml model,
// or the classifier the detector brought (`own`).
class BinaryClassifier {
 public:
  std::string kind;
  std::string file;  // where it was loaded from ("" when just trained), for messages
  std::vector<std::string> feature_names;
  cv::Mat mean, scale;  // 1 x F, CV_32F
  cv::Ptr<cv::ml::StatModel> model;
  PlattScaling platt;  // svm_rbf: the SVM's decision value to a probability
  std::shared_ptr<OwnClassifier> own;  // set instead of `model` for a detector's own classifier
  LearnedDetector::Provenance provenance;
  std::uint64_t seed = 0;
  int examples = 0, attacked = 0;  // training rows, and those labelled 1
  std::vector<double> environment_tuning_scores;  // trained elsewhere: P on those environments' clean tuning queries

  cv::Mat standardise(const cv::Mat& rows) const {
    cv::Mat out(rows.size(), CV_32F);
    for (int r = 0; r < rows.rows; ++r) out.row(r) = (rows.row(r) - mean) / scale;
    return out;
  }
  double probability(const std::vector<float>& x) const {
    const cv::Mat row = standardise(cv::Mat(1, static_cast<int>(x.size()), CV_32F, const_cast<float*>(x.data())));
    if (own) return std::clamp(own->probability(row.ptr<float>(0), row.cols), 0.0, 1.0);
    if (kind == "random_trees") {
      // Share of trees voting "attacked".
      cv::Mat votes;
      model.dynamicCast<cv::ml::RTrees>()->getVotes(row, votes, 0);
      // Row 0 holds the class labels, row 1 the vote counts.
      double attacked = 0, total = 0;
      for (int c = 0; c < votes.cols; ++c) {
        const int count = votes.at<int>(1, c);
        total += count;
        if (votes.at<int>(0, c) == 1) attacked += count;
      }
      return total > 0 ? attacked / total : 0.0;
    }
    cv::Mat out;
    model->predict(row, out, cv::ml::StatModel::RAW_OUTPUT);
    if (kind == "svm_rbf") return platt.probability(out.at<float>(0, 0));
    return std::clamp(static_cast<double>(out.at<float>(0, 0)), 0.0, 1.0);
  }
};

std::vector<ParamSpec> learnedDetectorParams() {
  return {pathParam("model", "", "trained model file; empty: trained by the run into <output>/detectors/"),
          stringParam("classifier", "logistic_regression", {"logistic_regression", "random_trees", "svm_rbf"},
                      "OpenCV ml classifier trained by advpr train-detector (svm_rbf: probabilities by Platt scaling)"),
          doubleParam("threshold", 0.5, 0.0, 1.0, "P(attacked) above which a query is flagged")};
}

LearnedDetector::LearnedDetector(const Params& p)
    : model_param_(p.getString("model")), classifier_kind_(p.getString("classifier")),
      threshold_(p.getDouble("threshold")) {}

void LearnedDetector::fit(const DetectorSetup& setup) {
  used_descriptor_ = setup.descriptor;
  used_dataset_ = setup.trained_elsewhere ? std::string() : setup.dataset;
  used_dim_ = setup.reference ? static_cast<long long>(setup.reference->cols()) : -1;
  fitFeatures(setup);
  std::error_code ec;
  if (!model_param_.empty() && fs::is_regular_file(model_param_, ec)) loadModel(model_param_);
}
LearnedDetector::~LearnedDetector() = default;
LearnedDetector::LearnedDetector(const LearnedDetector&) = default;

double LearnedDetector::probability(const DetectionInput& input) const {
  if (!classifier_) return probabilityOfFeatures({});  // says there is no model, before features() runs
  return probabilityOfFeatures(features(input));
}

const LearnedDetector::Provenance& LearnedDetector::provenance() const {
  static const Provenance none;
  return classifier_ ? classifier_->provenance : none;
}

double LearnedDetector::probabilityOfFeatures(const std::vector<float>& x) const {
  if (!classifier_)
    fail("learned detector has no trained model: run `advpr train-detector MANIFEST`, or leave `model` empty so "
         "the run trains one");
  if (x.size() != classifier_->feature_names.size())
    fail("learned detector produced {} features, its model was trained on {}", x.size(),
         classifier_->feature_names.size());
  for (std::size_t k = 0; k < x.size(); ++k)
    if (!std::isfinite(x[k])) fail("learned detector feature '{}' is not finite", classifier_->feature_names[k]);
  const double p = classifier_->probability(x);
  if (!std::isfinite(p))
    fail("learned detector's model{} gave a non-finite probability; retrain it",
         classifier_->file.empty() ? std::string() : " " + classifier_->file);
  return p;
}

DetectionReport LearnedDetector::detect(const DetectionInput& input, Rng&) {
  const double p = probability(input);
  return {p > threshold_, p};
}

namespace {

// At least 4 finite rows of the declared features, labelled both ways; returns the attacked count.
int checkTrainingSet(const FeatureMatrix& examples, const std::vector<int>& labels, std::size_t features) {
  if (examples.cols() != static_cast<Eigen::Index>(features))
    fail("training rows have {} features, the detector declares {}", examples.cols(), features);
  if (examples.rows() != static_cast<Eigen::Index>(labels.size()) || examples.rows() < 4)
    fail("training needs at least 4 labelled examples, got {} rows and {} labels", examples.rows(), labels.size());
  int positives = 0;
  for (int y : labels) positives += y == 1;
  if (positives == 0 || positives == static_cast<int>(labels.size()))
    fail("training needs both clean and attacked examples ({} of {} attacked)", positives, labels.size());
  if (!examples.allFinite()) fail("training rows contain NaN or infinite features");
  return positives;
}

// Each feature's mean and standard deviation over the training rows.
void fitStandardisation(const cv::Mat& rows, BinaryClassifier& c) {
  cv::Mat mean, sd;
  cv::reduce(rows, mean, 0, cv::REDUCE_AVG);
  cv::Mat centred = rows - cv::repeat(mean, rows.rows, 1);
  cv::reduce(centred.mul(centred), sd, 0, cv::REDUCE_AVG);
  cv::sqrt(sd, sd);
  sd.setTo(1.0f, sd < 1e-12f);  // a constant feature stays at 0 after standardising
  c.mean = mean;
  c.scale = sd;
}

// An RBF SVM (C = 1, gamma = 1 / features: scikit-learn's SVC defaults on
// standardised features, as Carson et al. 2022 train theirs) and the Platt
// sigmoid of its decision values on the training rows.
cv::Ptr<cv::ml::SVM> trainRbfSvm(const cv::Mat& x, const std::vector<int>& labels, PlattScaling& platt) {
  auto svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setKernel(cv::ml::SVM::RBF);
  svm->setC(1.0);
  svm->setGamma(1.0 / x.cols);
  svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 100000, 1e-6));
  cv::Mat y(static_cast<int>(labels.size()), 1, CV_32S, const_cast<int*>(labels.data()));
  svm->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y));
  cv::Mat decisions;
  svm->predict(x, decisions, cv::ml::StatModel::RAW_OUTPUT);
  std::vector<double> f(static_cast<std::size_t>(decisions.rows));
  for (int r = 0; r < decisions.rows; ++r) f[static_cast<std::size_t>(r)] = decisions.at<float>(r, 0);
  platt = fitPlatt(f, labels);
  return svm;
}

// OpenCV's classifier of c.kind trained on standardised rows `x`.
void fitModel(const cv::Mat& x, const std::vector<int>& labels, std::uint64_t seed, BinaryClassifier& c) {
  cv::Mat y(static_cast<int>(labels.size()), 1, CV_32F);
  for (int r = 0; r < y.rows; ++r) y.at<float>(r, 0) = static_cast<float>(labels[r]);
  if (c.own) {
    FeatureMatrix rows(x.rows, x.cols);
    for (int r = 0; r < x.rows; ++r)
      for (int k = 0; k < x.cols; ++k) rows(r, k) = x.at<float>(r, k);
    c.own->train(rows, labels, seed);
    return;
  }
  cv::setRNGSeed(static_cast<int>(seed & 0x7fffffff));  // random trees draw from OpenCV's RNG
  if (c.kind == "svm_rbf") {
    c.model = trainRbfSvm(x, labels, c.platt);
  } else if (c.kind == "random_trees") {
    auto rt = cv::ml::RTrees::create();
    rt->setMaxDepth(8);
    rt->setMinSampleCount(4);
    rt->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, 100, 0));
    cv::Mat yi;
    y.convertTo(yi, CV_32S);
    rt->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, yi));
    c.model = rt;
  } else {
    auto lr = cv::ml::LogisticRegression::create();
    lr->setLearningRate(0.1);
    lr->setIterations(2000);
    lr->setRegularization(cv::ml::LogisticRegression::REG_L2);
    lr->setTrainMethod(cv::ml::LogisticRegression::BATCH);
    lr->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y));
    c.model = lr;
  }
  if (!c.model->isTrained()) fail("the {} classifier did not train", c.kind);
}

// The model file: features, standardisation, counts, provenance and OpenCV's model.
std::string modelFileText(const BinaryClassifier& c) {
  const auto& provenance = c.provenance;
  cv::FileStorage fsw(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fsw << "advpr_model" << 1 << "classifier" << c.kind << "seed" << std::to_string(c.seed);
  fsw << "features" << "[";
  for (const auto& n : c.feature_names) fsw << n;
  fsw << "]";
  fsw << "mean" << c.mean << "scale" << c.scale;
  fsw << "examples" << c.examples << "attacked_examples" << c.attacked;
  if (c.kind == "svm_rbf") fsw << "platt_a" << c.platt.a << "platt_b" << c.platt.b;
  if (!c.environment_tuning_scores.empty())
    fsw << "environment_tuning_scores" << cv::Mat(c.environment_tuning_scores, true).reshape(1, 1);
  fsw << "training" << "{";
  // FileStorage reads a string opening with '[' or '{' as a structure: quote those.
  for (const auto& [k, v] : provenance) fsw << k << (!v.empty() && (v[0] == '[' || v[0] == '{') ? "'" + v + "'" : v);
  fsw << "}";
  fsw << "model" << "{";
  if (c.own) {
    for (const auto& [name, m] : c.own->state())
      fsw << name << cv::Mat(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_32F, const_cast<float*>(m.data()));
  } else {
    c.model->write(fsw);
  }
  fsw << "}";
  return fsw.releaseAndGetString();
}

bool isOpenCvClassifier(const std::string& kind) {
  return kind == "logistic_regression" || kind == "random_trees" || kind == "svm_rbf";
}

// A detector's own classifier's matrices, each checked (shape against its
// data, finite) before the classifier judges their names and shapes.
void readOwnState(const cv::FileNode& model, int features, const fs::path& file, OwnClassifier& own) {
  if (!model.isMap()) fail("{}: the model's 'model' section is not a mapping of matrices; retrain it", file.string());
  OwnClassifier::State state;
  for (const cv::FileNode& node : model) {
    const cv::Mat m = readMatrix(node, node.name(), file);
    if (m.type() != CV_32F || !allFinite(m))
      fail("{}: the model's '{}' is not a finite float matrix (the file was edited or damaged); retrain it",
           file.string(), node.name());
    FeatureMatrix values(m.rows, m.cols);
    for (int r = 0; r < m.rows; ++r)
      for (int k = 0; k < m.cols; ++k) values(r, k) = m.at<float>(r, k);
    state.emplace_back(node.name(), std::move(values));
  }
  try {
    own.setState(state, features);
  } catch (const std::exception& e) {
    fail("{}: {}; retrain it with `advpr train-detector`", file.string(), e.what());
  }
}

}  // namespace

void LearnedDetector::train(const FeatureMatrix& examples, const std::vector<int>& labels, std::uint64_t seed,
                            const Provenance& provenance, const fs::path& out) {
  const auto names = featureNames();
  const int positives = checkTrainingSet(examples, labels, names.size());
  auto c = std::make_shared<BinaryClassifier>();
  c->kind = classifier_kind_;
  if (!isOpenCvClassifier(c->kind)) {
    c->own = ownClassifier(c->kind);
    if (!c->own) fail("classifier '{}' is neither OpenCV ml's nor one this detector brings", c->kind);
  }
  c->feature_names = names;
  cv::Mat rows(static_cast<int>(examples.rows()), static_cast<int>(examples.cols()), CV_32F);
  for (int r = 0; r < rows.rows; ++r)
    for (int k = 0; k < rows.cols; ++k) rows.at<float>(r, k) = examples(r, k);
  fitStandardisation(rows, *c);
  fitModel(c->standardise(rows), labels, seed, *c);
  c->provenance = provenance;
  c->seed = seed;
  c->examples = static_cast<int>(labels.size());
  c->attacked = positives;
  writeFileAtomic(out, modelFileText(*c));
  classifier_ = std::move(c);
}

void LearnedDetector::storeEnvironmentTuningScores(const std::vector<double>& scores, const fs::path& out) {
  if (!classifier_) fail("no trained model to store tuning scores with in {}", out.string());
  auto c = std::make_shared<BinaryClassifier>(*classifier_);
  c->environment_tuning_scores = scores;
  writeFileAtomic(out, modelFileText(*c));
  classifier_ = std::move(c);
}

const std::vector<double>& LearnedDetector::environmentTuningScores() const {
  static const std::vector<double> none;
  return classifier_ ? classifier_->environment_tuning_scores : none;
}

namespace {

// OpenCV ml's model of c.kind, each entry checked before OpenCV reads it.
void readOpenCvModel(const cv::FileStorage& fsr, std::size_t features, const fs::path& file, BinaryClassifier& c) {
  checkEveryMatrix(fsr["model"], "model", file);
  if (c.kind == "logistic_regression") checkLogisticModel(fsr["model"], features, file);
  if (c.kind == "random_trees") checkRandomTreesModel(fsr["model"], features, file);
  if (c.kind == "svm_rbf") checkSvmModel(fsr["model"], features, file);
  c.model->read(fsr["model"]);
  if (!c.model->isTrained())
    fail("{}: the model's {} classifier is not trained (the file was edited or damaged); retrain it", file.string(),
         c.kind);
  if (c.kind == "svm_rbf") c.platt = readPlatt(fsr, file);
  if (c.kind == "logistic_regression" &&
      !allFinite(c.model.dynamicCast<cv::ml::LogisticRegression>()->get_learnt_thetas()))
    fail("{}: the model's weights hold NaN or infinite values; retrain it", file.string());
}

}  // namespace

void LearnedDetector::loadModel(const fs::path& file) {
  auto c = std::make_shared<BinaryClassifier>();
  checkModelText(file);
  try {
    cv::FileStorage fsr(file.string(), cv::FileStorage::READ);
    if (!fsr.isOpened() || fsr["advpr_model"].empty())
      fail("{}: not an advpr detector model; train one with `advpr train-detector`", file.string());
    for (const char* section : {"classifier", "features", "mean", "scale", "model"})
      if (fsr[section].empty())
        fail("{}: the model file has no '{}' section (truncated or edited); retrain it with `advpr train-detector`",
             file.string(), section);
    fsr["classifier"] >> c->kind;
    for (const auto& n : fsr["features"]) c->feature_names.push_back(static_cast<std::string>(n));
    c->mean = readMatrix(fsr["mean"], "mean", file);
    c->scale = readMatrix(fsr["scale"], "scale", file);
    if (c->kind != classifier_kind_)
      fail("{}: the model is a {} classifier, but this detector is configured with classifier: {}; retrain it or "
           "set classifier: {}", file.string(), c->kind, classifier_kind_, c->kind);
    if (c->kind == "random_trees") c->model = cv::ml::RTrees::create();
    else if (c->kind == "logistic_regression") c->model = cv::ml::LogisticRegression::create();
    else if (c->kind == "svm_rbf") c->model = cv::ml::SVM::create();
    else if (!(c->own = ownClassifier(c->kind))) fail("{}: unknown classifier '{}'", file.string(), c->kind);
    const auto names = featureNames();
    if (c->feature_names != names || c->mean.cols != static_cast<int>(names.size()))
      fail("{}: the model was trained for other features ({} of them) than this detector computes ({}); retrain it",
           file.string(), c->feature_names.size(), names.size());
    if (c->own) {
      readOwnState(fsr["model"], static_cast<int>(names.size()), file, *c->own);
    } else {
      readOpenCvModel(fsr, names.size(), file, *c);
    }
    if (!allFinite(c->mean) || !allFinite(c->scale))
      fail("{}: the model's standardisation holds NaN or infinite values; retrain it", file.string());
    checkTrainedFor(fsr, file, used_descriptor_, used_dim_, used_dataset_);
    c->environment_tuning_scores = readTuningScores(fsr, file);
  } catch (const Error&) {
    throw;
  } catch (const cv::Exception& e) {
    fail("{}: not a readable detector model ({}); retrain it with `advpr train-detector`", file.string(), e.what());
  } catch (const std::exception& e) {  // OpenCV's parser throws std::length_error on some damaged files
    fail("{}: not a readable detector model ({}); retrain it with `advpr train-detector`", file.string(), e.what());
  }
  c->file = file.string();
  c->provenance = provenanceOf(file);
  classifier_ = std::move(c);
}

std::string LearnedDetector::trainingKeyOf(const fs::path& file) {
  for (const auto& [k, v] : provenanceOf(file))
    if (k == "key") return v;
  return "";
}

LearnedDetector::Provenance LearnedDetector::provenanceOf(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return {};
  try {
    cv::FileStorage fsr(file.string(), cv::FileStorage::READ);
    Provenance entries;
    if (!fsr.isOpened()) return entries;
    for (const cv::FileNode& node : fsr["training"]) {
      std::string value;
      node >> value;
      entries.emplace_back(node.name(), value);
    }
    return entries;
  } catch (const std::exception&) {  // cv::Exception, or the parser's std::length_error: unreadable, so untrained
    return {};
  }
}

}  // namespace advpr
