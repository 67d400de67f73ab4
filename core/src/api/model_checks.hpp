// Internal to libadvpr_core: OpenCV ml's model readers trust their input
// (the fuzzer crashed LogisticRegression::read with a renamed entry and
// RTrees::read with a missing `var_type` and an empty forest), so a model
// file's OpenCV section is checked entry by entry before OpenCV reads it.
// Each fails naming the file and what is wrong.
#pragma once
#include <opencv2/core.hpp>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace advpr {

struct PlattScaling;

// A random forest over `features` inputs, two classes: its counts, index
// lists and every tree a full binary tree in depth-first order whose splits
// name an input that exists.
void checkRandomTreesModel(const cv::FileNode& model, std::size_t features, const std::filesystem::path& file);
// A two-class C-SVC: `features`-long support vectors, one decision
// function whose coefficients and indices match them.
void checkSvmModel(const cv::FileNode& model, std::size_t features, const std::filesystem::path& file);

// A matrix with at least one value, all finite.
bool allFinite(const cv::Mat& m);
// An opencv-matrix node, read only once its declared size matches its data.
cv::Mat readMatrix(const cv::FileNode& node, const std::string& what, const std::filesystem::path& file);
// Every matrix anywhere under `node` (named by its path from `where`) checked as readMatrix checks one.
void checkEveryMatrix(const cv::FileNode& node, const std::string& where, const std::filesystem::path& file,
                      int depth = 0);
// OpenCV's LogisticRegression over `features` inputs, every entry it reads present and of the right shape.
void checkLogisticModel(const cv::FileNode& model, std::size_t features, const std::filesystem::path& file);
// The model's provenance against what the detector is used for (an empty or negative use checks nothing).
void checkTrainedFor(const cv::FileStorage& fsr, const std::filesystem::path& file, const std::string& used_descriptor,
                     long long used_dim, const std::string& used_dataset);
// An SVM model's Platt sigmoid, refused by name when absent or not finite.
PlattScaling readPlatt(const cv::FileStorage& fsr, const std::filesystem::path& file);

// A model trained elsewhere: its probabilities on those environments' clean
// tuning queries (`environment_tuning_scores`, each in [0, 1]); empty when absent.
std::vector<double> readTuningScores(const cv::FileStorage& fsr, const std::filesystem::path& file);

// A file advpr could have written as a model: text that opens with
// FileStorage's YAML header and `advpr_model:`, no control bytes, at most 256 MiB.
void checkModelText(const std::filesystem::path& file);

}  // namespace advpr
