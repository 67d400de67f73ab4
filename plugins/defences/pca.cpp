// Projection onto the reference's leading principal subspace: what the map
// varies along is kept, an attack's energy outside it is dropped. The
// reference goes through the same projection, so both live in the subspace.
#include <advpr/defence.hpp>
#include <advpr/error.hpp>

#include <Eigen/Eigenvalues>

namespace advpr {
namespace {
class PcaDefence : public Defence {
 public:
  explicit PcaDefence(const Params& p) : components_(p.get<int>("components")), energy_(p.getDouble("energy")) {}
  DefenceSpace space() const override { return DefenceSpace::Feature; }
  bool appliesToReference() const override { return true; }
  void fit(const FeatureMatrix& reference) override {
    if (reference.rows() < 2) fail("defence 'pca' needs at least 2 reference descriptors, got {}", reference.rows());
    // In double: the covariance of thousands of float rows loses the small
    // eigenvalues' digits otherwise, and the subspace would depend on them.
    const Eigen::MatrixXd x = reference.cast<double>();
    const Eigen::RowVectorXd mean = x.colwise().mean();
    const Eigen::MatrixXd centred = x.rowwise() - mean;
    const Eigen::MatrixXd covariance = centred.transpose() * centred / static_cast<double>(x.rows() - 1);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(covariance);
    if (eig.info() != Eigen::Success) fail("defence 'pca': the reference covariance has no eigen-decomposition");
    // Eigen sorts ascending: the leading components are the last columns.
    const Eigen::VectorXd values = eig.eigenvalues().reverse();
    const double total = std::max(values.sum(), 1e-300);
    int k = 0;
    for (double kept = 0; k < values.size() && (components_ > 0 ? k < components_ : kept < energy_ * total); ++k)
      kept += values[k];
    k = std::clamp(k, 1, static_cast<int>(values.size()));
    basis_ = eig.eigenvectors().rowwise().reverse().leftCols(k);
    mean_ = mean;
  }
  void transformFeatures(Eigen::Ref<FeatureRow> row, Rng&) const override {
    if (row.size() != mean_.size())
      fail("defence 'pca' was fitted on {}-d references but got a {}-d query", mean_.size(), row.size());
    const Eigen::RowVectorXd centred = row.cast<double>() - mean_;
    row = (mean_ + (centred * basis_) * basis_.transpose()).cast<float>();
  }

 private:
  int components_;
  double energy_;
  Eigen::MatrixXd basis_;  // D x k, orthonormal columns
  Eigen::RowVectorXd mean_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::PcaDefence>("pca",
      "projects every descriptor onto the reference's leading PCA subspace (feature defence)",
      {advpr::intParam("components", 0, 0, 100000, "components kept; 0: as many as `energy` needs"),
       advpr::doubleParam("energy", 0.9, 0.01, 1.0, "share of the reference's variance kept (when components is 0)")});
}
