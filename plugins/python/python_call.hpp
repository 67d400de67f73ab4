// Internal to the Python script loader: how a C++ interface calls a Python
// plugin. Every call takes the GIL (advpr's threads run C++ in parallel and
// take turns in Python), and a Python exception becomes an advpr::Error that
// names the file and line it came from, the plugin and the method, with the
// Python traceback; the kernel adds the method, descriptor, trial and step.
#pragma once
#include <advpr/error.hpp>
#include <advpr/features.hpp>
#include <advpr/plugin.hpp>

#include <opencv2/core/mat.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>

namespace advpr::python {

namespace py = pybind11;

// A Python object that may be dropped from any thread (and after the call
// that made it): its reference is released under the GIL.
class PyRef {
 public:
  PyRef() = default;
  explicit PyRef(py::object object);
  PyRef(const PyRef&);
  PyRef(PyRef&&) noexcept = default;
  PyRef& operator=(const PyRef&) = delete;
  PyRef& operator=(PyRef&& other) noexcept;  // GIL held (the old object is released)
  ~PyRef();
  const py::object& get() const { return object_; }

 private:
  py::object object_;
};

// One registered class: what the decorator declared.
struct PluginSource {
  PluginKind kind = PluginKind::Detector;
  std::string name;
  std::string file;  // the .py file
  int line = 0;      // where the class's __init__ is
  PyRef cls;
  PyRef registration;  // the decorator's dict (space, applies_to_reference, ...)
};
using SourcePtr = std::shared_ptr<const PluginSource>;

// "python detector 'x' (file.py:12)"
std::string describe(const PluginSource& source);
// Turns the Python exception being handled into an advpr::Error.
[[noreturn]] void raiseFromPython(const PluginSource& source, const char* method, py::error_already_set& error);
// repr(object), cut to a readable length (for messages about return values).
std::string shortRepr(const py::handle& object);
// "file.py:34" for a method of the class (where a bad return value came from).
std::string methodLocation(const PluginSource& source, const char* method);

// Calls f() with the GIL held; a Python exception names source and method.
// Keeps the calling thread's Python thread state for the thread's lifetime:
// without it every call from a kernel thread made and destroyed one (~10 us).
void keepThreadState();

// A number a plugin returned, as a double; anything else (a str, a complex,
// 10**400, None) fails naming the plugin, the method, `what` and the value.
double realNumber(const PluginSource& source, const char* method, const char* what, const py::handle& value);

// An index a plugin returned, as an int: a Python or NumPy integer (not a
// bool, a float or a str) that fits one; anything else fails naming the
// plugin, the method, `what` and the value.
int wholeNumber(const PluginSource& source, const char* method, const char* what, const py::handle& value);

// A yes/no a plugin returned: a bool, a NumPy bool or the int 0 or 1; anything
// else ('yes', 0.5, [True]) fails naming the plugin, the method, `what` and the
// value, where Python's truth value would take any non-empty str as True.
bool truthValue(const PluginSource& source, const char* method, const char* what, const py::handle& value);

// A process a plugin forks that comes back into advpr's code (it would go
// on with the run and write its parts) ends there, silently, on leaving the
// call (advpr/process.hpp: advpr's own children are advpr's).
void endIfForkedChild();
struct ForkedChildEnds {
  ~ForkedChildEnds() { endIfForkedChild(); }
};

template <typename F>
auto withPython(const PluginSource& source, const char* method, F&& f) -> decltype(f()) {
  const ForkedChildEnds child_ends;
  keepThreadState();
  py::gil_scoped_acquire gil;
  try {
    return f();
  } catch (py::error_already_set& e) {
    raiseFromPython(source, method, e);
  } catch (const py::cast_error& e) {
    fail("{} {}(): {} (at {})", describe(source), method, e.what(), methodLocation(source, method));
  }
}

// The instance of a plugin, released under the GIL when the adapter goes.
class PythonInstance {
 public:
  PythonInstance(SourcePtr source, py::object instance) : source_(std::move(source)), instance_(std::move(instance)) {}
  const PluginSource& source() const { return *source_; }
  const SourcePtr& sourcePtr() const { return source_; }
  const py::object& object() const { return instance_.get(); }
  bool has(const char* method) const;  // GIL held
  // An independent copy (copy.deepcopy) for a parallel traverse.
  PythonInstance clone() const;
  // A class attribute (needs_distances, ...) read once; GIL held.
  bool flag(const char* attribute, bool otherwise) const;

 private:
  SourcePtr source_;
  PyRef instance_;
};

// advpr.plugin's Context and Step classes, looked up once when the first
// script is loaded (loadScript, GIL held) rather than on every call.
void cachePluginTypes();
const py::object& contextType();
const py::object& stepType();

// NumPy views of advpr's buffers: no copy; read-only unless `writable`.
py::array viewOf(const float* data, py::ssize_t n);
py::array viewOf(const float* data, py::ssize_t rows, py::ssize_t cols);
py::array viewOf(const double* data, py::ssize_t n);
py::array viewOf(const FeatureMatrix* matrix);
py::array writableView(float* data, py::ssize_t n);
py::array viewOf(const cv::Mat& image, bool writable = false);  // H x W (x C) uint8
// A list of image views, built when a plugin first reads it.
py::object lazyImages(const std::vector<cv::Mat>* images);

}  // namespace advpr::python
