// Feature matrices: one row per image, row-major so a row is contiguous.
#pragma once
#include <Eigen/Core>

namespace advpr {
using FeatureMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using FeatureRow = Eigen::Matrix<float, 1, Eigen::Dynamic>;
}  // namespace advpr
