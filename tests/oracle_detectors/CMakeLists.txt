# Two cheating detectors (issue 22), built out of tree against an installed
# advpr, as a third party would: tests/oracle_detectors.sh runs them in the
# loop on Gardens Point and checks that neither beats the robot's odometry.
cmake_minimum_required(VERSION 3.18)
project(advpr_oracle_detectors LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(advpr REQUIRED)
set(ADVPR_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR})
advpr_add_plugin(detector_oracles oracle_detectors.cpp)
