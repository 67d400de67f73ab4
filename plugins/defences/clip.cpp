// Clipping to the reference's value range: an attack that writes values no
// reference descriptor has (the paper's flat and random attacks outside the
// data's range) is pulled back into it. Per dimension by default.
#include <advpr/defence.hpp>
#include <advpr/error.hpp>

namespace advpr {
namespace {
class ClipDefence : public Defence {
 public:
  explicit ClipDefence(const Params& p) : per_dimension_(p.getString("range") == "dimension") {}
  DefenceSpace space() const override { return DefenceSpace::Feature; }
  bool appliesToReference() const override { return false; }  // the reference is inside its own range
  void fit(const FeatureMatrix& reference) override {
    if (reference.rows() == 0) fail("defence 'clip' needs a non-empty reference");
    if (per_dimension_) {
      low_ = reference.colwise().minCoeff();
      high_ = reference.colwise().maxCoeff();
    } else {
      low_ = FeatureRow::Constant(reference.cols(), reference.minCoeff());
      high_ = FeatureRow::Constant(reference.cols(), reference.maxCoeff());
    }
  }
  void transformFeatures(Eigen::Ref<FeatureRow> row, Rng&) const override {
    if (row.size() != low_.size())
      fail("defence 'clip' was fitted on {}-d references but got a {}-d query", low_.size(), row.size());
    row = row.cwiseMax(low_).cwiseMin(high_);
  }

 private:
  bool per_dimension_;
  FeatureRow low_, high_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::ClipDefence>("clip", "clips every query descriptor to the reference's value range (feature defence)",
      {advpr::stringParam("range", "dimension", {"dimension", "global"},
                          "the range of each dimension over the reference, or of all its values")});
}
