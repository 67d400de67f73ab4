# An advpr plugin built out of tree, against an installed advpr:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/advpr/is/installed
#   cmake --build build
#   ADVPR_PLUGIN_PATH=$PWD/build advpr plugins
cmake_minimum_required(VERSION 3.18)
project(advpr_template_plugins LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(advpr REQUIRED)

# advpr_add_plugin comes with the advpr package: a MODULE library linked to the plugin API
# (advpr::api) alone, with --no-undefined: calling into the kernel is a link error.
set(ADVPR_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR})
advpr_add_plugin(attack_gaussian gaussian_attack.cpp)
advpr_add_plugin(detector_route_prior route_prior_detector.cpp)
advpr_add_plugin(detector_percentile percentile_detector.cpp)
