// Feature files: NumPy .npy (float32/float64, 2-D, C or Fortran order) and
// CSV (one row per frame, comma-separated numbers, optional header line).
#pragma once
#include <advpr/features.hpp>

#include <filesystem>
#include <string>
#include <string_view>

namespace advpr {

FeatureMatrix readNpy(const std::filesystem::path& path);
// The parsers behind the readers, on bytes already read (`name` for messages; fuzzed).
FeatureMatrix parseNpy(std::string_view bytes, const std::filesystem::path& name);
FeatureMatrix parseFeatureCsv(const std::string& text, const std::filesystem::path& name);
void writeNpy(const std::filesystem::path& path, const FeatureMatrix& m);  // float32, atomic
FeatureMatrix readFeatureCsv(const std::filesystem::path& path);
// By extension (.npy or .csv); anything else is an error naming the file.
FeatureMatrix readFeatureFile(const std::filesystem::path& path);
// Throws naming `what`, the row and column of the first NaN/Inf.
void checkFinite(const FeatureMatrix& m, const std::string& what);

}  // namespace advpr
