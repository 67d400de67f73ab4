// A Python class as an advpr Defence (docs/python.md, "Defences").
#include "python_plugins.hpp"

#include <advpr/defence.hpp>

namespace advpr::python {
namespace {

class PythonDefence : public Defence {
 public:
  explicit PythonDefence(PythonInstance instance) : py_(std::move(instance)) {
    withPython(py_.source(), "__init__", [&] {
      const py::object& r = py_.source().registration.get();
      space_ = r["space"].cast<std::string>() == "image" ? DefenceSpace::Image : DefenceSpace::Feature;
      applies_to_reference_ = r["applies_to_reference"].cast<bool>();
      random_ = r["random"].cast<bool>();
      const char* method = space_ == DefenceSpace::Image ? "transform_image" : "transform_features";
      if (!py_.has(method)) fail("{} has no {}(self, ..., seed) method", describe(py_.source()), method);
      has_fit_ = py_.has("fit");
    });
  }
  DefenceSpace space() const override { return space_; }
  bool appliesToReference() const override { return applies_to_reference_; }
  bool isRandom() const override { return random_; }

  void fit(const FeatureMatrix& reference) override {
    if (has_fit_) withPython(py_.source(), "fit", [&] { py_.object().attr("fit")(viewOf(&reference)); });
  }

  cv::Mat transformImage(const cv::Mat& image, Rng& rng) const override {
    const std::uint64_t seed = rng();
    return withPython(py_.source(), "transform_image", [&] {
      py::object result = py_.object().attr("transform_image")(viewOf(image), seed);
      py::array_t<std::uint8_t> pixels;
      try {
        pixels = py::array_t<std::uint8_t, py::array::c_style>::ensure(result);
      } catch (py::error_already_set&) {
      }
      const bool same = pixels && pixels.ndim() == (image.channels() == 1 ? 2 : 3) && pixels.shape(0) == image.rows &&
                        pixels.shape(1) == image.cols && (image.channels() == 1 || pixels.shape(2) == image.channels()) &&
                        py::array(result).dtype().is(py::dtype::of<std::uint8_t>());
      if (!same)
        fail("{}: transform_image() returned {}; it returns a uint8 array of the input's shape ({}x{}x{}) (at {})",
             describe(py_.source()),
             py::hasattr(result, "shape") && py::hasattr(result, "dtype")
                 ? fmt::format("an array of shape {} and dtype {}", py::repr(result.attr("shape")).cast<std::string>(),
                               py::str(result.attr("dtype")).cast<std::string>())
                 : shortRepr(result),
             image.rows, image.cols, image.channels(), methodLocation(py_.source(), "transform_image"));
      cv::Mat out(image.rows, image.cols, image.type());
      std::memcpy(out.data, pixels.data(), out.total() * out.elemSize());
      return out;
    });
  }

  void transformFeatures(Eigen::Ref<FeatureRow> row, Rng& rng) const override {
    const std::uint64_t seed = rng();
    withPython(py_.source(), "transform_features",
               [&] { py_.object().attr("transform_features")(writableView(row.data(), row.size()), seed); });
  }

 private:
  PythonInstance py_;
  DefenceSpace space_ = DefenceSpace::Feature;
  bool applies_to_reference_ = true, random_ = false, has_fit_ = false;
};

}  // namespace

std::unique_ptr<PluginBase> makeDefence(PythonInstance instance) {
  return std::make_unique<PythonDefence>(std::move(instance));
}

}  // namespace advpr::python
