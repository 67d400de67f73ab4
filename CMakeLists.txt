cmake_minimum_required(VERSION 3.18)
project(advpr VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
option(ADVPR_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ADVPR_BUILD_BENCH "Build the benchmarks" ON)
# ADVPR_SANITIZE=ON: every target with ASan + UBSan (scripts/sanitize.sh).
# ADVPR_FUZZ=ON (clang only): the kernel with fuzzer-no-link + ASan/UBSan and
# the libFuzzer targets in fuzz/, nothing else (scripts/fuzz.sh).
option(ADVPR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ADVPR_FUZZ "Build only the kernel and the libFuzzer targets (clang)" OFF)
if(ADVPR_SANITIZE OR ADVPR_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ADVPR_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# The build tree mirrors the install layout (bin/, lib/, lib/advpr/plugins/) so
# that one rule -- plugins live in <exe>/../lib/advpr/plugins -- finds plugins
# both in a build tree and in an installed prefix.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
# Plugins always live in <prefix>/lib/advpr/plugins (the loader's rule), and
# installed binaries find libadvpr_core through a relative RPATH.
set(ADVPR_PLUGIN_SUBDIR lib/advpr/plugins)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set(ADVPR_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/lib/advpr/plugins)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs objdetect dnn ml videoio)
find_package(Boost 1.70 REQUIRED COMPONENTS filesystem)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
# Every JSON file advpr writes or reads (records, plans, parts) goes through nlohmann-json:
# hand-built format strings and substring reads do not survive a new field.
find_package(nlohmann_json 3.2 REQUIRED)
find_package(Threads REQUIRED)
# The results database (`advpr db`, docs/results-db.md): one SQLite file across studies.
find_package(SQLite3 REQUIRED)

execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  OUTPUT_VARIABLE ADVPR_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ADVPR_GIT_HASH)
  set(ADVPR_GIT_HASH "unknown")
endif()

include(cmake/advprPlugin.cmake)

add_subdirectory(core)
if(ADVPR_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()
add_subdirectory(apps)
# Python (Debian: python3-dev, pybind11-dev, python3-numpy) is optional: plugins
# written in Python and `import advpr` need it (docs/python.md). Debian's
# /usr/bin/python3 is the one with NumPy, PyTorch and scikit-learn, so it is
# preferred over a python3 earlier on PATH.
option(ADVPR_WITH_PYTHON "Build Python plugin support and the advpr Python module when pybind11 is found" ON)
set(ADVPR_HAVE_PYTHON OFF)
if(ADVPR_WITH_PYTHON AND NOT ADVPR_SANITIZE)
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module Development.Embed)
  if(Python3_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(ADVPR_HAVE_PYTHON ON)
  else()
    message(STATUS "pybind11 or Python 3 not found: no Python plugins or module (apt-get install pybind11-dev python3-dev)")
  endif()
endif()
add_subdirectory(plugins)
if(ADVPR_HAVE_PYTHON)
  add_subdirectory(python)
endif()

if(ADVPR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ADVPR_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# --- install: headers, core library, CLI, plugins, tools, CMake package ---
include(CMakePackageConfigHelpers)
install(DIRECTORY core/include/advpr DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS advpr_api advpr_core EXPORT advprTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS advpr_image_codecs LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})  # found beside libadvpr_api
install(EXPORT advprTargets NAMESPACE advpr:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/advpr)
configure_package_config_file(cmake/advprConfig.cmake.in
  ${PROJECT_BINARY_DIR}/advprConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/advpr)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/advprConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/advprConfig.cmake
              ${PROJECT_BINARY_DIR}/advprConfigVersion.cmake
              cmake/advprPlugin.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/advpr)
install(PROGRAMS tools/report.py DESTINATION ${CMAKE_INSTALL_DATADIR}/advpr/tools)
install(FILES tools/report_pages.py tools/report_detectors.py tools/db_report.py DESTINATION ${CMAKE_INSTALL_DATADIR}/advpr/tools)
