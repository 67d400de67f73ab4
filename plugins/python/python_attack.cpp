// A Python class as an advpr Attack (docs/python.md, "Attacks"): the query
// copy is handed as a writable NumPy view, the rest read-only.
#include "python_plugins.hpp"

#include <advpr/attack.hpp>

#include <optional>

namespace advpr::python {
namespace {

// The indices an attack returns: a list or a 1-D array of integers. None, floats, a 2-D array, a generator
// or a bool mask is an error (a default-constructed array_t is an empty array, not null: they read as "changed
// nothing"); an index beyond int32 is named as it was, not as -1. Range, order and uniqueness: the kernel's check.
std::vector<int> locations(const PythonInstance& py, const char* method, const py::object& result) {
  std::optional<py::array_t<std::int64_t>> indices;
  const bool sequence = py::isinstance<py::list>(result) || py::isinstance<py::tuple>(result) ||
                        py::isinstance<py::array>(result);
  try {
    py::array any = sequence ? py::array::ensure(result) : py::array();
    if (sequence && any && any.ndim() == 1 &&
        (any.dtype().kind() == 'i' || any.dtype().kind() == 'u' || (any.size() == 0 && any.dtype().kind() == 'f')))
      indices = py::array_t<std::int64_t, py::array::forcecast>::ensure(any);
  } catch (py::error_already_set&) {
  }
  if (!indices)
    fail("{}: {}() returned {}; it returns the indices it changed (a list or 1-D array of ints), sorted (at {})",
         describe(py.source()), method, shortRepr(result), methodLocation(py.source(), method));
  std::vector<int> out(static_cast<std::size_t>(indices->size()));
  for (py::ssize_t i = 0; i < indices->size(); ++i) {
    const std::int64_t v = indices->at(i);
    if (v < 0 || v > INT32_MAX)
      fail("{}: {}() returned index {} (position {} of its list); an index is a location of the query, from 0 (at {})",
           describe(py.source()), method, v, i, methodLocation(py.source(), method));
    out[static_cast<std::size_t>(i)] = static_cast<int>(v);
  }
  return out;
}

class PythonAttack : public Attack {
 public:
  explicit PythonAttack(PythonInstance instance) : py_(std::move(instance)) {
    withPython(py_.source(), "__init__", [&] {
      space_ = py_.source().registration.get()["space"].cast<std::string>() == "image" ? AttackSpace::Image
                                                                                        : AttackSpace::Feature;
      ground_truth_ = py_.flag("uses_ground_truth", false);
      const char* method = space_ == AttackSpace::Image ? "attack_image" : "attack_features";
      if (!py_.has(method)) fail("{} has no {}(self, ..., ctx) method", describe(py_.source()), method);
    });
  }
  AttackSpace space() const override { return space_; }
  bool usesGroundTruth() const override { return ground_truth_; }

  std::vector<int> attackFeatures(Eigen::Ref<FeatureRow> q, const FeatureAttackContext& ctx, Rng& rng) const override {
    const std::uint64_t seed = rng();
    return withPython(py_.source(), "attack_features", [&] {
      py::object context = contextType()(
          py::arg("reference") = viewOf(&ctx.reference), py::arg("query") = viewOf(&ctx.query),
          py::arg("query_index") = ctx.query_index, py::arg("fraction") = ctx.fraction,
          py::arg("value_min") = ctx.value_min, py::arg("value_max") = ctx.value_max, py::arg("seed") = seed);
      return locations(py_, "attack_features",
                       py_.object().attr("attack_features")(writableView(q.data(), q.size()), context));
    });
  }

  std::vector<int> attackImage(cv::Mat& image, const ImageAttackContext& ctx, Rng& rng) const override {
    const std::uint64_t seed = rng();
    return withPython(py_.source(), "attack_image", [&] {
      py::object context = contextType()(
          py::arg("lazy_reference") = lazyImages(&ctx.reference), py::arg("lazy_query") = lazyImages(&ctx.query),
          py::arg("query_index") = ctx.query_index, py::arg("fraction") = ctx.fraction,
          py::arg("true_reference") = ground_truth_ ? py::object(py::int_(ctx.true_reference)) : py::object(py::none()),
          py::arg("seed") = seed);
      return locations(py_, "attack_image", py_.object().attr("attack_image")(viewOf(image, true), context));
    });
  }

 private:
  PythonInstance py_;
  AttackSpace space_ = AttackSpace::Feature;
  bool ground_truth_ = false;
};

}  // namespace

std::unique_ptr<PluginBase> makeAttack(PythonInstance instance) {
  return std::make_unique<PythonAttack>(std::move(instance));
}

}  // namespace advpr::python
