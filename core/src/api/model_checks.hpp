// Internal to libadvpr_core: OpenCV ml's model readers trust their input
// (the fuzzer crashed LogisticRegression::read with a renamed entry and
// RTrees::read with a missing `var_type` and an empty forest), so a model
// file's OpenCV section is checked entry by entry before OpenCV reads it.
// Each fails naming the file and what is wrong.
#pragma once
#include <opencv2/core.hpp>

#include <cstddef>
#include <filesystem>

namespace advpr {

// A random forest over `features` inputs, two classes: its counts, index
// lists and every tree a full binary tree in depth-first order whose splits
// name an input that exists.
void checkRandomTreesModel(const cv::FileNode& model, std::size_t features, const std::filesystem::path& file);
// A two-class C-SVC: `features`-long support vectors, one decision
// function whose coefficients and indices match them.
void checkSvmModel(const cv::FileNode& model, std::size_t features, const std::filesystem::path& file);

}  // namespace advpr
