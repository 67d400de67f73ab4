// advpr._advpr: the kernel for Python (python/advpr/__init__.py wraps it).
// Every call releases the GIL while the kernel works, so plugins written in
// Python run from its threads; SIGINT during a run stops it at its next safe
// point as in the CLI and raises KeyboardInterrupt.
#include <advpr/error.hpp>
#include <advpr/interrupt.hpp>

#include "live/live.hpp"
#include "plugin/registry.hpp"
#include "run/experiment.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <variant>

#include <csignal>
#include <iostream>

namespace py = pybind11;

namespace {

// advpr's SIGINT/SIGTERM handlers for the length of a call, then Python's again.
class KernelSignals {
 public:
  KernelSignals() {
    sigaction(SIGINT, nullptr, &int_);
    sigaction(SIGTERM, nullptr, &term_);
    advpr::clearInterrupt();
    advpr::installInterruptHandlers();
  }
  ~KernelSignals() {
    advpr::releaseInterruptHandlers();
    advpr::clearInterrupt();  // handled: raised as KeyboardInterrupt
    sigaction(SIGINT, &int_, nullptr);
    sigaction(SIGTERM, &term_, nullptr);
  }

 private:
  struct sigaction int_ {}, term_ {};
};

std::vector<std::string> run(const std::string& manifest, const std::vector<std::string>& overrides, bool force,
                             bool multirun, bool progress) {
  std::vector<std::filesystem::path> folders;
  {
    py::gil_scoped_release release;
    KernelSignals signals;
    advpr::Registry registry;
    advpr::RunOptions options;
    options.overrides = overrides;
    options.force = force;
    options.multirun = multirun;
    options.log = progress ? &std::cerr : nullptr;
    folders = advpr::runManifestFile(manifest, registry, options);
  }
  return {folders.begin(), folders.end()};
}

int validate(const std::string& manifest, const std::vector<std::string>& overrides, bool multirun) {
  py::gil_scoped_release release;
  KernelSignals signals;
  advpr::Registry registry;
  return advpr::validateManifestFile(manifest, registry, overrides, multirun);
}

py::list plugins(const std::vector<std::string>& plugin_path) {
  std::vector<const advpr::LoadedPlugin*> found;
  advpr::Registry registry;
  {
    py::gil_scoped_release release;
    registry.loadDefault({plugin_path.begin(), plugin_path.end()});
    found = registry.all();
  }
  py::list out;
  for (const auto* p : found) {
    py::list params;
    for (const auto& s : p->info.params) {
      py::dict d;
      d["name"] = s.name;
      d["type"] = advpr::toString(s.type);
      // In its own type (bool, int, float, str), as the plugin declares it; not its text.
      d["default"] = std::visit([](const auto& v) { return py::cast(v); }, s.default_value);
      d["min"] = s.min ? py::object(py::float_(*s.min)) : py::object(py::none());
      d["max"] = s.max ? py::object(py::float_(*s.max)) : py::object(py::none());
      d["choices"] = s.choices;
      d["doc"] = s.doc;
      params.append(d);
    }
    py::dict d;
    d["kind"] = advpr::toString(p->info.kind);
    d["name"] = p->info.name;
    d["summary"] = p->info.summary;
    d["library"] = p->library.string();
    d["params"] = params;
    out.append(d);
  }
  return out;
}

// The live pipeline with the registry its plugins came from.
class Live {
 public:
  Live(const std::string& manifest, const std::vector<std::string>& overrides, const std::string& descriptor,
       const std::string& method) {
    advpr::LiveOptions options;
    options.overrides = overrides;
    options.descriptor = descriptor;
    options.method = method;
    options.log = &std::cerr;
    py::gil_scoped_release release;
    pipeline_ = std::make_unique<advpr::LivePipeline>(manifest, registry_, options);
  }
  // image: H x W (grey) or H x W x 3 (BGR, as OpenCV and cv2 give it), uint8; read in place.
  py::dict step(const py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>& image, double odometry) {
    if (image.ndim() != 2 && !(image.ndim() == 3 && (image.shape(2) == 3 || image.shape(2) == 1)))
      throw advpr::Error("LivePipeline.step: the image is H x W or H x W x 3 (BGR) uint8");
    const int channels = image.ndim() == 3 ? static_cast<int>(image.shape(2)) : 1;
    const cv::Mat frame(static_cast<int>(image.shape(0)), static_cast<int>(image.shape(1)), CV_8UC(channels),
                        const_cast<std::uint8_t*>(image.data()));
    advpr::LiveStep s;
    {
      py::gil_scoped_release release;
      s = pipeline_->step(frame, odometry);
    }
    return toDict(s);
  }
  py::dict stepBatch(int frame, double odometry) {
    advpr::LiveStep s;
    {
      py::gil_scoped_release release;
      s = pipeline_->stepBatchFrame(frame, odometry);
    }
    return toDict(s);
  }
  void reset() {
    py::gil_scoped_release release;
    pipeline_->reset();
  }
  const advpr::LivePipeline& pipeline() const { return *pipeline_; }

 private:
  static py::dict toDict(const advpr::LiveStep& s) {
    py::dict d;
    d["frame"] = s.step;
    d["reference"] = s.reference;
    d["reference_name"] = s.reference_name;
    d["position"] = s.position;
    d["distance"] = s.distance;
    d["estimate"] = s.estimate ? py::object(py::float_(*s.estimate)) : py::object(py::none());
    d["flagged"] = s.flagged;
    d["score"] = s.score ? py::object(py::float_(*s.score)) : py::object(py::none());
    d["state"] = s.state_name;
    d["latency_ms"] = s.latency_ms;
    return d;
  }
  advpr::Registry registry_;
  std::unique_ptr<advpr::LivePipeline> pipeline_;
};

}  // namespace

PYBIND11_MODULE(_advpr, m) {
  m.doc() = "advpr's kernel (use the advpr package, not this module)";
  static py::exception<advpr::Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const advpr::Interrupted& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    } catch (const advpr::Error& e) {
      error(e.what());
    }
  });
  m.def("run", &run, py::arg("manifest"), py::arg("overrides"), py::arg("force"), py::arg("multirun"),
        py::arg("progress"));
  m.def("validate", &validate, py::arg("manifest"), py::arg("overrides"), py::arg("multirun"));
  m.def("plugins", &plugins, py::arg("plugin_path"));
  py::class_<Live>(m, "LivePipeline")
      .def(py::init<const std::string&, const std::vector<std::string>&, const std::string&, const std::string&>(),
           py::arg("manifest"), py::arg("overrides"), py::arg("descriptor"), py::arg("method"))
      .def("step", &Live::step, py::arg("image"), py::arg("odometry") = 1.0)
      .def("step_batch", &Live::stepBatch, py::arg("frame"), py::arg("odometry") = 1.0)
      .def("reset", &Live::reset)
      .def_property_readonly("descriptor", [](const Live& l) { return l.pipeline().descriptorLabel(); })
      .def_property_readonly("method", [](const Live& l) { return l.pipeline().methodName(); })
      .def_property_readonly("unit", [](const Live& l) { return l.pipeline().unit(); })
      .def_property_readonly("reference_count", [](const Live& l) { return l.pipeline().referenceCount(); })
      .def_property_readonly("batch_frames", [](const Live& l) { return l.pipeline().batchQueryCount(); });
  m.attr("abi_version") = advpr::kAbiVersion;
  m.attr("version") = advpr::kVersion;
}
