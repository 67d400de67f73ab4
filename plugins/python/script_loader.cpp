// libadvpr_script_loader_py.so: reads plugin scripts (.py files on the
// plugin path) for the registry. It starts an interpreter the first time one
// is read -- Debian's CPython, the one with NumPy, PyTorch and scikit-learn --
// or joins the one already running when advpr itself was imported from
// Python, imports the file, and registers each class its decorators declared
// (python/advpr/plugin.py) as a PluginInfo whose factory builds the class
// with the manifest's checked parameters as keyword arguments.
#include "python_plugins.hpp"

#include <advpr/plugin.hpp>
#include <advpr/plugin_kinds.hpp>

#include <pybind11/embed.h>
#include <pybind11/stl.h>

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>

namespace advpr::python {
namespace {

namespace fs = std::filesystem;

// The advpr package (python/advpr) lies at <loader's folder>/../python, in
// the build tree and in an installed prefix alike.
fs::path packageFolder() {
  Dl_info info{};
  dladdr(reinterpret_cast<void*>(&packageFolder), &info);
  return fs::path(info.dli_fname).parent_path().parent_path() / "python";
}

// Python cannot be unloaded once started: keep this library and libpython
// mapped (RTLD_NODELETE) and libpython's symbols global, which NumPy's
// extension modules resolve against.
void pinLibraries() {
  Dl_info info{};
  dladdr(reinterpret_cast<void*>(&pinLibraries), &info);
  dlopen(info.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
  dladdr(reinterpret_cast<void*>(&Py_IsInitialized), &info);
  dlopen(info.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE | RTLD_GLOBAL);
}

// $ADVPR_EMBEDDED_PYTHON, else the interpreter advpr was built against.
std::string embeddedPython() {
  const char* chosen = std::getenv("ADVPR_EMBEDDED_PYTHON");
  return chosen && *chosen ? chosen : ADVPR_PYTHON_EXECUTABLE;
}

void startPython() {
  static std::once_flag once;
  std::call_once(once, [] {
    pinLibraries();
    if (Py_IsInitialized()) return;  // advpr was imported from Python
    // The build's interpreter, not the first python3 on PATH: an activated
    // virtualenv or a pyenv build would lend its prefix, and its site-packages
    // lack Debian's NumPy (docs/python.md). No signal handlers: SIGINT stays
    // advpr's (a run stops at a safe point).
    PyConfig config;
    PyConfig_InitPythonConfig(&config);
    config.install_signal_handlers = 0;
    const std::string program = embeddedPython();
    PyConfig_SetBytesString(&config, &config.program_name, program.c_str());
    py::initialize_interpreter(&config, 0, nullptr, false);
    {
      py::gil_scoped_acquire gil;
      auto path = py::module_::import("sys").attr("path").cast<py::list>();
      path.insert(0, packageFolder().string());
      py::module_::import("advpr.plugin").attr("_guard_process")();  // advpr's own process: os._exit raises
    }
    PyEval_SaveThread();  // every call takes the GIL from here on, from any thread
  });
  py::gil_scoped_acquire gil;
  auto path = py::module_::import("sys").attr("path").cast<py::list>();
  const std::string folder = packageFolder().string();
  if (!path.contains(folder)) path.insert(0, folder);
}

ParamSpec paramSpec(const py::dict& p) {
  ParamSpec spec;
  spec.name = p["name"].cast<std::string>();
  const auto type = p["type"].cast<std::string>();
  if (type == "bool") {
    spec.type = ParamType::Bool;
    spec.default_value = p["default"].cast<bool>();
  } else if (type == "int") {
    spec.type = ParamType::Int;
    spec.default_value = p["default"].cast<std::int64_t>();
  } else if (type == "double") {
    spec.type = ParamType::Double;
    spec.default_value = p["default"].cast<double>();
  } else {
    spec.type = ParamType::String;
    spec.default_value = p["default"].cast<std::string>();
  }
  if (!p["min"].is_none()) spec.min = p["min"].cast<double>();
  if (!p["max"].is_none()) spec.max = p["max"].cast<double>();
  spec.choices = p["choices"].cast<std::vector<std::string>>();
  spec.doc = p["doc"].cast<std::string>();
  spec.is_path = p["path"].cast<bool>();
  return spec;
}

PluginKind kindOf(const std::string& kind) {
  if (const auto k = enumFromName<PluginKind>(kind)) return *k;
  fail("internal: python plugin kind '{}'", kind);
}

// The script binding of each kind (plugin_kinds.hpp); a descriptor cannot be a script.
std::unique_ptr<PluginBase> adapt(PluginKind kind, PythonInstance instance) {
  return withPluginInterface(kind, [&](auto tag) -> std::unique_ptr<PluginBase> {
    using Interface = typename decltype(tag)::type;
    if constexpr (std::is_same_v<Interface, Detector>) return makeDetector(std::move(instance));
    else if constexpr (std::is_same_v<Interface, Attack>) return makeAttack(std::move(instance));
    else if constexpr (std::is_same_v<Interface, Defence>) return makeDefence(std::move(instance));
    else if constexpr (std::is_same_v<Interface, PlaceMatcher>) return makeMatcher(std::move(instance));
    else if constexpr (std::is_same_v<Interface, Navigator>) return makeNavigator(std::move(instance));
    else if constexpr (std::is_same_v<Interface, Descriptor>) fail("python plugins cannot be {}s", enumName(kind));
    else static_assert(kNoSuchInterface<Interface>, "a plugin kind without a script binding");
  });
}

py::object pythonValue(const ParamValue& v) {
  return std::visit([](const auto& x) -> py::object { return py::cast(x); }, v);
}

PluginInfo pluginInfo(const py::dict& r) {
  auto source = std::make_shared<PluginSource>();
  source->kind = kindOf(r["kind"].cast<std::string>());
  source->name = r["name"].cast<std::string>();
  source->file = r["file"].cast<std::string>();
  source->line = r["line"].cast<int>();
  source->cls = PyRef(r["cls"]);
  source->registration = PyRef(r);
  PluginInfo info;
  info.kind = source->kind;
  info.name = source->name;
  info.summary = r["summary"].cast<std::string>();
  if (info.summary.empty()) info.summary = "python plugin";
  info.summary += " [" + fs::path(source->file).filename().string() + "]";
  for (const auto& p : r["params"].cast<py::list>()) info.params.push_back(paramSpec(p.cast<py::dict>()));
  SourcePtr shared = source;
  info.create = [shared](const Params& params) -> std::unique_ptr<PluginBase> {
    PythonInstance instance = withPython(*shared, "__init__", [&] {
      py::dict kwargs;
      for (const auto& [name, value] : params.values()) kwargs[py::str(name)] = pythonValue(value);
      return PythonInstance(shared, shared->cls.get()(**kwargs));
    });
    return adapt(shared->kind, std::move(instance));
  };
  return info;
}

}  // namespace

void loadScript(const char* path, PluginRegistrar& registrar) {
  startPython();
  py::gil_scoped_acquire gil;
  py::list registered;
  try {
    registered = py::module_::import("advpr.plugin").attr("_load")(path);
    cachePluginTypes();
  } catch (py::error_already_set& e) {
    std::string where = e.what();
    try {
      auto w = py::module_::import("advpr.plugin").attr("_where")(e.value(), path, py::none(), py::none(), e.trace()).cast<py::tuple>();
      where = fmt::format("{}:{}: {}\n{}", w[0].cast<std::string>(), w[1].cast<int>(), py::str(e.value()).cast<std::string>(),
                          w[2].cast<std::string>());
    } catch (py::error_already_set&) {
    }
    std::string hint;
    if (e.matches(PyExc_ImportError))
      hint = fmt::format("\n(advpr's Python is {} with prefix {}: install the module for it -- Debian's python3-... "
                         "package -- or name another interpreter with ADVPR_EMBEDDED_PYTHON; docs/python.md)",
                         embeddedPython(), py::module_::import("sys").attr("prefix").cast<std::string>());
    fail("importing it raised: {}{}", where, hint);
  }
  if (registered.empty())
    fail("it declares no plugin: decorate a class with @advpr.detector(...), @advpr.attack(...), ... "
         "(docs/python.md), or name a helper module with a leading '_' so the plugin path skips it");
  for (const auto& r : registered) registrar.add(pluginInfo(r.cast<py::dict>()));
}

}  // namespace advpr::python

extern "C" __attribute__((visibility("default"))) int advpr_plugin_abi_version() { return ::advpr::kAbiVersion; }
extern "C" __attribute__((visibility("default"))) void advpr_load_script(const char* path,
                                                                         ::advpr::PluginRegistrar& registrar) {
  ::advpr::python::loadScript(path, registrar);
}
