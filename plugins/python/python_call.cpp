#include "python_call.hpp"

#include <advpr/process.hpp>

#include <fmt/format.h>

#include <climits>

#include <unistd.h>

namespace advpr::python {

namespace {
py::object* context_type = nullptr;  // never released: the interpreter outlives every plugin
py::object* step_type = nullptr;
}  // namespace

void endIfForkedChild() {
  if (!inAdvprProcess()) ::_exit(0);  // a child the plugin forked, back in advpr's code
}

void cachePluginTypes() {
  if (context_type) return;
  auto module = py::module_::import("advpr.plugin");
  context_type = new py::object(module.attr("Context"));
  step_type = new py::object(module.attr("Step"));
}
const py::object& contextType() { return *context_type; }
const py::object& stepType() { return *step_type; }

PyRef::PyRef(py::object object) : object_(std::move(object)) {}
PyRef::PyRef(const PyRef& other) {
  py::gil_scoped_acquire gil;
  object_ = other.object_;
}
PyRef& PyRef::operator=(PyRef&& other) noexcept {
  object_ = std::move(other.object_);
  return *this;
}
PyRef::~PyRef() {
  if (!object_) return;
  py::gil_scoped_acquire gil;
  object_ = py::object();
}

void keepThreadState() {
  thread_local bool kept = false;
  if (kept) return;
  py::gil_scoped_acquire gil;
  gil.inc_ref();  // never drops to zero: the state lives as long as the thread
  kept = true;
}

std::string describe(const PluginSource& source) {
  return fmt::format("python {} '{}' ({}:{})", enumName(source.kind), source.name, source.file, source.line);
}

std::string shortRepr(const py::handle& object) {
  std::string text = py::repr(object).cast<std::string>();
  if (text.size() > 160) text = text.substr(0, 150) + "... (" + std::to_string(text.size()) + " characters)";
  return text;
}

std::string methodLocation(const PluginSource& source, const char* method) {
  try {
    auto where = py::module_::import("advpr.plugin").attr("_method_line")(source.cls.get(), method).cast<py::tuple>();
    const auto file = where[0].cast<std::string>();
    if (!file.empty()) return fmt::format("{}:{}", file, where[1].cast<int>());
  } catch (py::error_already_set&) {
  }
  return fmt::format("{}:{}", source.file, source.line);
}

void raiseFromPython(const PluginSource& source, const char* method, py::error_already_set& error) {
  std::string file = source.file, text = error.what();
  int line = source.line;
  try {
    auto where = py::module_::import("advpr.plugin")
                     .attr("_where")(error.value(), source.file, source.cls.get(), method,
                                     error.trace() ? error.trace() : py::object(py::none()))
                     .cast<py::tuple>();
    file = where[0].cast<std::string>();
    line = where[1].cast<int>();
    text = where[2].cast<std::string>();
  } catch (const std::exception&) {  // an error raised by advpr's own conversions has no traceback to read
  }
  const std::string type = error.type() ? py::str(error.type().attr("__name__")).cast<std::string>() : "error";
  const std::string message = error.value() ? py::str(error.value()).cast<std::string>() : "";
  fail("{} raised {} in {}() at {}:{}: {}\n{}", describe(source), type, method, file, line, message, text);
}

namespace {
std::string typeName(const py::handle& value) { return py::str(value.get_type().attr("__name__")).cast<std::string>(); }

// A return of the wrong kind: its value and type, and what it should have been (`rule`).
[[noreturn]] void refuseReturn(const PluginSource& source, const char* method, const char* what, const py::handle& value,
                               const char* rule) {
  fail("{}: {}() returned {} {} of type {}; it is {} (at {})", describe(source), method, what, shortRepr(value),
       typeName(value), rule, methodLocation(source, method));
}
}  // namespace

double realNumber(const PluginSource& source, const char* method, const char* what, const py::handle& value) {
  const bool real = !py::isinstance<py::str>(value) && !py::isinstance<py::bytes>(value) && !PyComplex_Check(value.ptr()) &&
                    PyNumber_Check(value.ptr());
  if (real) {
    try {
      return py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>();
    } catch (py::error_already_set& e) {  // 10**400: too large for a double
      fail("{}: {}() returned {} {}, which is no double ({}) (at {})", describe(source), method, what, shortRepr(value),
           py::str(e.value()).cast<std::string>(), methodLocation(source, method));
    }
  }
  refuseReturn(source, method, what, value, "a real number (int, float or a NumPy scalar)");
}

int wholeNumber(const PluginSource& source, const char* method, const char* what, const py::handle& value) {
  const bool integer = !PyBool_Check(value.ptr()) && PyIndex_Check(value.ptr()) && !PyFloat_Check(value.ptr());
  if (integer) {
    const py::int_ number(py::reinterpret_borrow<py::object>(value));
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(number.ptr(), &overflow);
    if (overflow == 0 && v >= INT_MIN && v <= INT_MAX) return static_cast<int>(v);
    fail("{}: {}() returned {} {}, which does not fit an int (at {})", describe(source), method, what,
         shortRepr(value), methodLocation(source, method));
  }
  refuseReturn(source, method, what, value, "a whole number (an int or a NumPy integer)");
}

bool truthValue(const PluginSource& source, const char* method, const char* what, const py::handle& value) {
  if (PyBool_Check(value.ptr())) return value.ptr() == Py_True;
  const bool numpy_bool = py::str(value.get_type().attr("__module__")).cast<std::string>() == "numpy" &&
                          typeName(value).rfind("bool", 0) == 0;
  if (numpy_bool) return py::bool_(py::reinterpret_borrow<py::object>(value)).cast<bool>();
  if (PyLong_Check(value.ptr())) {
    if (PyObject_RichCompareBool(value.ptr(), py::int_(0).ptr(), Py_EQ) == 1) return false;
    if (PyObject_RichCompareBool(value.ptr(), py::int_(1).ptr(), Py_EQ) == 1) return true;
  }
  refuseReturn(source, method, what, value, "a bool (True or False; a NumPy bool or 0/1 also do)");
}

bool PythonInstance::has(const char* method) const { return py::hasattr(object(), method); }

PythonInstance PythonInstance::clone() const {
  return withPython(*source_, "copy.deepcopy", [&] {
    return PythonInstance(source_, py::module_::import("copy").attr("deepcopy")(object()));
  });
}

bool PythonInstance::flag(const char* attribute, bool otherwise) const {
  if (!py::hasattr(object(), attribute)) return otherwise;
  return py::bool_(object().attr(attribute)).cast<bool>();
}

namespace {
// Views keep no reference to their owner (advpr keeps the buffer alive for
// the call): a capsule that frees nothing is their base, so NumPy never copies.
py::capsule noOwner() {
  static int nothing = 0;
  return py::capsule(&nothing, [](void*) {});
}
py::array readOnly(py::array a) {
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}
}  // namespace

py::array viewOf(const float* data, py::ssize_t n) {
  return readOnly(py::array_t<float>({n}, {static_cast<py::ssize_t>(sizeof(float))}, data, noOwner()));
}
py::array viewOf(const float* data, py::ssize_t rows, py::ssize_t cols) {
  const auto f = static_cast<py::ssize_t>(sizeof(float));
  return readOnly(py::array_t<float>({rows, cols}, {cols * f, f}, data, noOwner()));
}
py::array viewOf(const double* data, py::ssize_t n) {
  return readOnly(py::array_t<double>({n}, {static_cast<py::ssize_t>(sizeof(double))}, data, noOwner()));
}
py::array viewOf(const FeatureMatrix* matrix) {
  if (!matrix || matrix->size() == 0) return py::none();
  return viewOf(matrix->data(), matrix->rows(), matrix->cols());
}
py::array writableView(float* data, py::ssize_t n) {
  return py::array_t<float>({n}, {static_cast<py::ssize_t>(sizeof(float))}, data, noOwner());
}
py::array viewOf(const cv::Mat& image, bool writable) {
  if (image.depth() != CV_8U)
    fail("internal: python plugins get 8-bit images, this one has OpenCV depth {}", image.depth());
  const py::ssize_t rows = image.rows, cols = image.cols, channels = image.channels();
  const py::ssize_t row_step = static_cast<py::ssize_t>(image.step[0]);
  py::array a = channels == 1
                    ? py::array_t<std::uint8_t>({rows, cols}, {row_step, channels}, image.data, noOwner())
                    : py::array_t<std::uint8_t>({rows, cols, channels}, {row_step, channels, py::ssize_t{1}},
                                                image.data, noOwner());
  return writable ? a : readOnly(a);
}

py::object lazyImages(const std::vector<cv::Mat>* images) {
  if (!images) return py::none();
  return py::cpp_function([images] {
    py::list out;
    for (const auto& image : *images) out.append(viewOf(image));
    return out;
  });
}

}  // namespace advpr::python
