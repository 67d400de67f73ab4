// advpr._advpr: the kernel for Python (python/advpr/__init__.py wraps it).
// Every call releases the GIL while the kernel works, so plugins written in
// Python run from its threads; SIGINT during a run stops it at its next safe
// point as in the CLI and raises KeyboardInterrupt.
#include <advpr/error.hpp>
#include <advpr/experiment.hpp>
#include <advpr/interrupt.hpp>
#include <advpr/registry.hpp>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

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
      d["default"] = advpr::toString(s.default_value);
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
  m.attr("abi_version") = advpr::kAbiVersion;
}
