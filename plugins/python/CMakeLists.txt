# The Python script loader (libadvpr_script_loader_py.so): plugins written
# in Python (docs/python.md). Built against Debian's CPython (/usr/bin/python3,
# the one with NumPy, PyTorch and scikit-learn) with pybind11 (pybind11-dev).
advpr_add_plugin(script_loader_py script_loader.cpp python_call.cpp python_detector.cpp python_attack.cpp
  python_defence.cpp python_matcher.cpp python_navigator.cpp)
target_link_libraries(advpr_script_loader_py PRIVATE pybind11::embed ${CMAKE_DL_LIBS})
# The interpreter the embedded Python takes its prefix from (its stdlib and site-packages), whatever python3
# or activated virtualenv comes first on PATH; ADVPR_EMBEDDED_PYTHON names another at run time.
target_compile_definitions(advpr_script_loader_py PRIVATE ADVPR_PYTHON_EXECUTABLE="${Python3_EXECUTABLE}")
# pybind11 wants its module code hidden; the two entry points are exported by attribute.
target_compile_options(advpr_script_loader_py PRIVATE -fvisibility=hidden)
