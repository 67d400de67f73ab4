// Feature files: NumPy .npy (float32/float64, 2-D, C or Fortran order) and
// CSV (one row per frame, comma-separated numbers, optional header line).
#pragma once
#include <advpr/features.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace advpr {

FeatureMatrix readNpy(const std::filesystem::path& path);
// The parsers behind the readers, on bytes already read (`name` for messages; fuzzed).
FeatureMatrix parseNpy(std::string_view bytes, const std::filesystem::path& name);
// What an .npy header declares, checked against the bytes that follow it.
struct NpyLayout {
  Eigen::Index rows = 0, cols = 0;
  std::size_t item = 4;  // bytes per value: 4 (float32) or 8 (float64)
  bool fortran = false;
  std::size_t data_offset = 0;
};
NpyLayout parseNpyHeader(std::string_view bytes, const std::filesystem::path& name);

// A read-only row-major float matrix whose values may live in a mapped file:
// mapNpy() maps a float32 C-order .npy instead of copying it (copying the
// cached 51 MB dot products into fresh memory was most of a cached run's
// start on Nordland). Copies share the storage.
class ReadOnlyMatrix {
 public:
  ReadOnlyMatrix() = default;
  explicit ReadOnlyMatrix(FeatureMatrix owned);
  Eigen::Index rows() const { return rows_; }
  Eigen::Index cols() const { return cols_; }
  bool empty() const { return rows_ == 0 || cols_ == 0; }
  const float* row(Eigen::Index r) const { return data_ + r * cols_; }
  Eigen::Map<const FeatureMatrix> view() const { return {data_, rows_, cols_}; }

 private:
  friend ReadOnlyMatrix mapNpy(const std::filesystem::path& path);
  std::shared_ptr<const void> storage_;
  const float* data_ = nullptr;
  Eigen::Index rows_ = 0, cols_ = 0;
};
// The .npy file's values, mapped where they are float32 in C order (else read
// and converted); errors as readNpy's.
ReadOnlyMatrix mapNpy(const std::filesystem::path& path);
FeatureMatrix parseFeatureCsv(const std::string& text, const std::filesystem::path& name);
void writeNpy(const std::filesystem::path& path, const Eigen::Ref<const FeatureMatrix>& m);  // float32, atomic
FeatureMatrix readFeatureCsv(const std::filesystem::path& path);
// By extension (.npy or .csv); anything else is an error naming the file.
FeatureMatrix readFeatureFile(const std::filesystem::path& path);
// Throws naming `what`, the row and column of the first NaN/Inf.
void checkFinite(const FeatureMatrix& m, const std::string& what);

}  // namespace advpr
