# 2: detector interface v2 (fit/clone, distance rows, odometry, state, image); navigator advances
set(ADVPR_ABI_VERSION 2 PARENT_SCOPE)
set(ADVPR_ABI_VERSION 2)
configure_file(include/advpr/version.hpp.in ${PROJECT_BINARY_DIR}/include/advpr/version.hpp @ONLY)

add_library(advpr_core SHARED
  src/ablation.cpp
  src/atomic_file.cpp
  src/attack.cpp
  src/attack_grid.cpp
  src/conformance.cpp
  src/dataset.cpp
  src/error.cpp
  src/interrupt.cpp
  src/learned_detector.cpp
  src/descriptor.cpp
  src/detector_stage.cpp
  src/detector_evaluation.cpp
  src/experiment.cpp
  src/feature_io.cpp
  src/manifest.cpp
  src/matching.cpp
  src/metrics.cpp
  src/paradigm.cpp
  src/params.cpp
  src/preprocessing.cpp
  src/registry.cpp
  src/report.cpp
  src/results.cpp
  src/roc.cpp
  src/run_inputs.cpp
  src/synthetic.cpp
  src/yaml_reader.cpp)
add_library(advpr::core ALIAS advpr_core)
set_target_properties(advpr_core PROPERTIES OUTPUT_NAME advpr_core VERSION ${PROJECT_VERSION} SOVERSION 0
  EXPORT_NAME core)
target_include_directories(advpr_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(advpr_core PRIVATE ADVPR_GIT_HASH="${ADVPR_GIT_HASH}")
target_link_libraries(advpr_core
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_ml fmt::fmt
  PRIVATE yaml-cpp Boost::filesystem ${CMAKE_DL_LIBS} Threads::Threads)
# yaml-cpp types appear in manifest.hpp; users of that header link it themselves.
target_include_directories(advpr_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

install(FILES ${PROJECT_BINARY_DIR}/include/advpr/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/advpr)
# report.py sits where the installed layout has it, so the build tree works alike.
configure_file(${PROJECT_SOURCE_DIR}/tools/report.py ${PROJECT_BINARY_DIR}/share/advpr/tools/report.py COPYONLY)
