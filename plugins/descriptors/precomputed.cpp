// Features computed elsewhere (e.g. a Python pipeline): reads the traverse's
// feature file (.npy float32/float64 N x D, or CSV). Optionally L2-normalises.
#include <advpr/descriptor.hpp>
#include <advpr/error.hpp>
#include <advpr/feature_io.hpp>

namespace advpr {
namespace {
class PrecomputedDescriptor : public Descriptor {
 public:
  explicit PrecomputedDescriptor(const Params& p) : l2_(p.getBool("l2_normalise")) {}
  int dim() const override { return dim_; }
  void fit(const Traverse& reference) override {
    dim_ = static_cast<int>(load(reference).cols());
    reference_file_ = reference.features;
  }

  FeatureMatrix describe(const Traverse& traverse, const ProgressFn& progress) const override {
    FeatureMatrix m = load(traverse);
    if (dim_ > 0 && m.cols() != dim_)
      fail("precomputed: {} features '{}' have {} dimensions but the reference features '{}' have {}; both "
           "traverses must come from the same descriptor -- check which file is the odd one",
           traverse.role, traverse.features.string(), m.cols(), reference_file_.string(), dim_);
    if (l2_) m.rowwise().normalize();
    if (progress) progress(traverse.size(), traverse.size());
    return m;
  }

 private:
  FeatureMatrix load(const Traverse& traverse) const {
    if (traverse.features.empty())
      fail("precomputed descriptor: the {} traverse has no 'features' file; set "
           "dataset.{}.features to a .npy or .csv file",
           traverse.role, traverse.role);
    FeatureMatrix m = readFeatureFile(traverse.features);
    if (static_cast<std::size_t>(m.rows()) != traverse.size())
      fail("'{}' has {} rows but the {} traverse has {} frames; one row per frame is required",
           traverse.features.string(), m.rows(), traverse.role, traverse.size());
    return m;
  }
  bool l2_;
  int dim_ = 0;
  std::filesystem::path reference_file_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::PrecomputedDescriptor>("precomputed",
      "reads per-frame features from the dataset's .npy/.csv files",
      {advpr::boolParam("l2_normalise", false, "L2-normalise each feature row")});
}
