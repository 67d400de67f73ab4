#include "api/model_checks.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>

#include "api/platt_scaling.hpp"

#include <cmath>
#include <string>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// A provenance entry of a model file's `training:` section ("" when absent).
std::string trainingEntry(const cv::FileStorage& fsr, const char* key) {
  const cv::FileNode node = fsr["training"][key];
  return node.empty() || !node.isString() ? std::string() : static_cast<std::string>(node);
}


[[noreturn]] void bad(const char* what, const std::filesystem::path& file, const std::string& why) {
  fail("{}: the model's {} {} (the file was edited or damaged); retrain it with `advpr train-detector`", file.string(),
       what, why);
}

bool isNumber(const cv::FileNode& n) { return n.isInt() || n.isReal(); }

// An int entry within [lo, hi].
int intIn(const cv::FileNode& map, const char* key, int lo, int hi, const char* what, const std::filesystem::path& file) {
  const cv::FileNode n = map[key];
  if (!n.isInt()) bad(what, file, fmt::format("has no integer '{}'", key));
  const int v = static_cast<int>(n);
  if (v < lo || v > hi) bad(what, file, fmt::format("'{}' is {}, not in [{}, {}]", key, v, lo, hi));
  return v;
}

// A sequence entry of `size` numbers (size < 0: any), each an integer in [lo, hi] when `integers`.
void numbers(const cv::FileNode& map, const char* key, int size, bool integers, double lo, double hi, const char* what,
             const std::filesystem::path& file) {
  const cv::FileNode n = map[key];
  if (!n.isSeq()) bad(what, file, fmt::format("has no list '{}'", key));
  if (size >= 0 && static_cast<int>(n.size()) != size)
    bad(what, file, fmt::format("list '{}' has {} values, not {}", key, n.size(), size));
  for (const auto& v : n) {
    if (integers ? !v.isInt() : !isNumber(v)) bad(what, file, fmt::format("list '{}' holds a non-number", key));
    const double x = v.real();
    if (!std::isfinite(x) || x < lo || x > hi) bad(what, file, fmt::format("list '{}' holds {}", key, x));
  }
}

// One tree's nodes from `i` at `depth`: a node with splits has two subtrees after it.
void subtree(const cv::FileNode& nodes, std::size_t& i, int depth, int features, const std::filesystem::path& file) {
  if (i >= nodes.size()) bad("random trees", file, "have a tree that ends inside a split");
  const cv::FileNode node = nodes[static_cast<int>(i++)];
  if (!node.isMap()) bad("random trees", file, "have a node that is not a mapping");
  if (intIn(node, "depth", 0, 1000, "random trees", file) != depth)
    bad("random trees", file, fmt::format("have a node at depth {} where {} follows", static_cast<int>(node["depth"]), depth));
  if (!isNumber(node["value"])) bad("random trees", file, "have a node without a value");
  intIn(node, "norm_class_idx", 0, 1, "random trees", file);
  const cv::FileNode splits = node["splits"];
  if (splits.empty()) return;  // a leaf
  if (!splits.isSeq() || splits.size() < 1) bad("random trees", file, "have splits that are not a list");
  for (const auto& s : splits) {
    if (!s.isMap() || !isNumber(s["quality"]) || !isNumber(s["le"]) || !s["in"].empty())
      bad("random trees", file, "have a split that is not an ordered one (var, quality, le)");
    intIn(s, "var", 0, features - 1, "random trees", file);
  }
  subtree(nodes, i, depth + 1, features, file);
  subtree(nodes, i, depth + 1, features, file);
}

}  // namespace

void checkRandomTreesModel(const cv::FileNode& model, std::size_t features, const std::filesystem::path& file) {
  const char* what = "random trees";
  const int f = static_cast<int>(features);
  if (!model.isMap()) bad(what, file, "are not a mapping");
  intIn(model, "format", 3, 3, what, file);
  intIn(model, "is_classifier", 1, 1, what, file);
  intIn(model, "var_all", f + 1, f + 1, what, file);
  intIn(model, "var_count", f, f, what, file);
  intIn(model, "ord_var_count", f, f, what, file);
  intIn(model, "cat_var_count", 1, 1, what, file);  // the class label
  if (!model["training_params"].isMap()) bad(what, file, "have no training_params");
  numbers(model, "var_idx", f, true, 0, f - 1, what, file);
  numbers(model, "var_type", f + 1, true, 0, 1, what, file);
  numbers(model, "cat_ofs", -1, true, 0, 1e6, what, file);
  numbers(model, "class_labels", 2, true, 0, 1, what, file);
  numbers(model, "missing_subst", f + 1, false, -1e30, 1e30, what, file);
  const int ntrees = intIn(model, "ntrees", 1, 100000, what, file);
  const cv::FileNode trees = model["trees"];
  if (!trees.isSeq() || static_cast<int>(trees.size()) != ntrees)
    bad(what, file, fmt::format("list {} trees where ntrees says {}", trees.isSeq() ? trees.size() : 0, ntrees));
  for (const auto& tree : trees) {
    const cv::FileNode nodes = tree["nodes"];
    if (!tree.isMap() || !nodes.isSeq() || nodes.size() < 1) bad(what, file, "have a tree without nodes");
    std::size_t i = 0;
    subtree(nodes, i, 0, f, file);
    if (i != nodes.size()) bad(what, file, fmt::format("have a tree with {} nodes after its last leaf", nodes.size() - i));
  }
}

void checkSvmModel(const cv::FileNode& model, std::size_t features, const std::filesystem::path& file) {
  const char* what = "SVM";
  const int f = static_cast<int>(features);
  if (!model.isMap()) bad(what, file, "is not a mapping");
  intIn(model, "format", 3, 3, what, file);
  if (model["svmType"].string() != "C_SVC") bad(what, file, "is not a C_SVC");
  const cv::FileNode kernel = model["kernel"];
  if (!kernel.isMap() || kernel["type"].string() != "RBF" || !isNumber(kernel["gamma"]) ||
      !std::isfinite(kernel["gamma"].real()) || kernel["gamma"].real() <= 0)
    bad(what, file, "has no RBF kernel with a positive gamma");
  if (!isNumber(model["C"]) || !(model["C"].real() > 0)) bad(what, file, "has no positive C");
  intIn(model, "var_count", f, f, what, file);
  intIn(model, "class_count", 2, 2, what, file);
  const int total = intIn(model, "sv_total", 1, 100000000, what, file);
  const cv::FileNode vectors = model["support_vectors"];
  if (!vectors.isSeq() || static_cast<int>(vectors.size()) != total)
    bad(what, file, fmt::format("lists {} support vectors where sv_total says {}", vectors.isSeq() ? vectors.size() : 0, total));
  for (const auto& v : vectors) {
    if (!v.isSeq() || static_cast<int>(v.size()) != f) bad(what, file, fmt::format("has a support vector not of {} values", f));
    for (const auto& x : v)
      if (!isNumber(x) || !std::isfinite(x.real())) bad(what, file, "has a support vector holding a non-number");
  }
  const cv::FileNode functions = model["decision_functions"];
  if (!functions.isSeq() || functions.size() != 1) bad(what, file, "has not one decision function (two classes)");
  const cv::FileNode df = functions[0];
  if (!df.isMap() || !isNumber(df["rho"]) || !std::isfinite(df["rho"].real())) bad(what, file, "has no finite rho");
  const int count = intIn(df, "sv_count", 1, total, what, file);
  numbers(df, "alpha", count, false, -1e30, 1e30, what, file);
  numbers(df, "index", count, true, 0, total - 1, what, file);
}

bool allFinite(const cv::Mat& m) { return !m.empty() && cv::checkRange(m, true, nullptr, -1e30, 1e30); }

// An opencv-matrix node read only once its declared size matches its data
// (a model edited to `rows: 1000000000` made OpenCV allocate gigabytes).
namespace {
void checkMatrix(const cv::FileNode& node, const std::string& what, const fs::path& file) {
  auto bad = [&](const std::string& why) {
    fail("{}: the model's '{}' {} (the file was edited or damaged); retrain it with `advpr train-detector`",
         file.string(), what, why);
  };
  if (!node.isMap() || !node["rows"].isInt() || !node["cols"].isInt() || !node["data"].isSeq())
    bad("is not a matrix (rows, cols, dt, data)");
  const long long rows = static_cast<int>(node["rows"]), cols = static_cast<int>(node["cols"]);
  if (rows < 0 || cols < 0 || rows > 100000 || cols > 100000 || rows * cols > 10000000)
    bad(fmt::format("declares {}x{} values", rows, cols));
  if (static_cast<long long>(node["data"].size()) != rows * cols)
    bad(fmt::format("declares {}x{} values but holds {}", rows, cols, node["data"].size()));
}
}  // namespace

cv::Mat readMatrix(const cv::FileNode& node, const std::string& what, const fs::path& file) {
  checkMatrix(node, what, file);
  cv::Mat m;
  node >> m;
  return m;
}

// OpenCV ml's readers also take matrices this code does not name (an SVM's
// class_labels, a forest's var_type): a fuzzed `rows:z2` made OpenCV
// allocate 8 GB. Every map that looks like a matrix (it has `dt` or `data`)
// is checked as readMatrix checks one, before OpenCV reads any of it.
void checkEveryMatrix(const cv::FileNode& node, const std::string& where, const fs::path& file, int depth) {
  if (depth > 32) fail("{}: the model nests more than 32 levels deep at '{}'; retrain it", file.string(), where);
  if (node.isMap() && (!node["dt"].empty() || !node["data"].empty())) return checkMatrix(node, where, file);
  if (!node.isMap() && !node.isSeq()) return;
  int index = 0;
  for (const cv::FileNode& child : node) {
    const std::string name = node.isMap() ? child.name() : std::to_string(index);
    checkEveryMatrix(child, where.empty() ? name : where + "." + name, file, depth + 1);
    ++index;
  }
}

// OpenCV's LogisticRegression::read trusts its input (the fuzzer crashed it
// with a renamed `n_labels`): every entry it reads is checked first.
void checkLogisticModel(const cv::FileNode& model, std::size_t features, const fs::path& file) {
  auto bad = [&](const std::string& why) {
    fail("{}: the model's logistic regression {} (the file was edited or damaged); retrain it with `advpr "
         "train-detector`", file.string(), why);
  };
  if (!model.isMap()) bad("is not a mapping");
  for (const char* key : {"alpha", "iterations", "norm", "train_method"})
    if (!model[key].isReal() && !model[key].isInt()) bad(fmt::format("has no number '{}'", key));
  auto matrix = [&](const char* key, int type, int rows, int cols) {
    if (model[key].empty() || !model[key].isMap()) bad(fmt::format("has no matrix '{}'", key));
    const cv::Mat m = readMatrix(model[key], key, file);
    if (m.type() != type || m.rows != rows || m.cols != cols)
      bad(fmt::format("matrix '{}' is {}x{} of type {}, not {}x{} of type {}", key, m.rows, m.cols, m.type(), rows, cols,
                      type));
  };
  matrix("learnt_thetas", CV_32F, 1, static_cast<int>(features) + 1);
  matrix("n_labels", CV_32S, 2, 1);
  matrix("o_labels", CV_32S, 2, 1);
}

// A model's provenance against what the detector is used for (an empty or negative use checks nothing).
void checkTrainedFor(const cv::FileStorage& fsr, const fs::path& file, const std::string& used_descriptor,
                     long long used_dim, const std::string& used_dataset) {
  auto refuse = [&](const char* what, const std::string& trained, const std::string& used) {
    fail("{}: the model was trained for {} '{}', but is being used for {} '{}'; train one for it (leave `model` "
         "empty, or `advpr train-detector`)", file.string(), what, trained.empty() ? "(not recorded)" : trained,
         what, used);
  };
  if (!used_descriptor.empty() && trainingEntry(fsr, "descriptor") != used_descriptor)
    refuse("descriptor", trainingEntry(fsr, "descriptor"), used_descriptor);
  if (used_dim >= 0 && trainingEntry(fsr, "descriptor_dim") != std::to_string(used_dim))
    refuse("descriptor dimension", trainingEntry(fsr, "descriptor_dim"), std::to_string(used_dim));
  if (!used_dataset.empty() && trainingEntry(fsr, "dataset") != used_dataset)
    refuse("data set", trainingEntry(fsr, "dataset"), used_dataset);
}

// An SVM model's Platt sigmoid, refused by name when absent or not finite.
PlattScaling readPlatt(const cv::FileStorage& fsr, const fs::path& file) {
  if (fsr["platt_a"].empty() || fsr["platt_b"].empty())
    fail("{}: the SVM model has no Platt scaling (platt_a, platt_b); retrain it", file.string());
  PlattScaling p;
  fsr["platt_a"] >> p.a;
  fsr["platt_b"] >> p.b;
  if (!std::isfinite(p.a) || !std::isfinite(p.b))
    fail("{}: the SVM model's Platt scaling holds NaN or infinite values; retrain it", file.string());
  return p;
}


std::vector<double> readTuningScores(const cv::FileStorage& fsr, const fs::path& file) {
  const cv::FileNode node = fsr["environment_tuning_scores"];
  if (node.empty()) return {};
  const cv::Mat m = readMatrix(node, "environment_tuning_scores", file);
  if (m.type() != CV_64F || m.rows != 1 || !allFinite(m) || cv::checkRange(m, true, nullptr, 0.0, 1.0 + 1e-12) == false)
    fail("{}: the model's environment_tuning_scores are not one row of probabilities (the file was edited or "
         "damaged); retrain it with `advpr train-detector`", file.string());
  return std::vector<double>(m.begin<double>(), m.end<double>());
}

// What advpr writes is text that opens with FileStorage's YAML header and
// `advpr_model:`; OpenCV's parser loops forever on some binary input (the
// fuzzer found one), so nothing else reaches it.
void checkModelText(const fs::path& file) {
  std::error_code ec;
  const auto size = fs::file_size(file, ec);
  if (ec) fail("{}: cannot read the detector model ({})", file.string(), ec.message());
  if (size > (std::uintmax_t{256} << 20))
    fail("{}: {} bytes is not a detector model advpr wrote (they are kilobytes to a few megabytes); retrain it",
         file.string(), size);
  const std::string text = readFile(file);
  static const std::string header = "%YAML:1.0\n---\nadvpr_model: ";
  if (text.compare(0, header.size(), header) != 0)
    fail("{}: not an advpr detector model (it does not open with advpr's model header); train one with `advpr "
         "train-detector`", file.string());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto b = static_cast<unsigned char>(text[i]);
    if (b < 0x20 && b != '\n' && b != '\r' && b != '\t')
      fail("{}: byte {} is a control character (0x{:02x}): the model file is damaged; retrain it with `advpr "
           "train-detector`", file.string(), i, b);
  }
}

}  // namespace advpr
