# 2: detector interface v2 (fit/clone, distance rows, odometry, state, image); navigator advances
set(ADVPR_ABI_VERSION 4 PARENT_SCOPE)
set(ADVPR_ABI_VERSION 4)
configure_file(include/advpr/version.hpp.in ${PROJECT_BINARY_DIR}/include/advpr/version.hpp @ONLY)

add_library(advpr_core SHARED
  src/attack/attack.cpp
  src/attack/attack_grid.cpp
  src/codecs/image_io.cpp
  src/config/manifest.cpp
  src/config/yaml_reader.cpp
  src/data/atomic_file.cpp
  src/data/dataset.cpp
  src/data/feature_io.cpp
  src/data/file_lock.cpp
  src/data/hash.cpp
  src/data/preprocessing.cpp
  src/data/synthetic.cpp
  src/memory/large_buffers.cpp
  src/describe/defend.cpp
  src/describe/run_inputs.cpp
  src/loop/ablation.cpp
  src/loop/detector_evaluation.cpp
  src/loop/detector_stage.cpp
  src/loop/paradigm.cpp
  src/loop/trial.cpp
  src/loop/trial_record.cpp
  src/match/matching.cpp
  src/match/perturbed_batch.cpp
  src/plugin/call_guard.cpp
  src/plugin/conformance.cpp
  src/plugin/defence.cpp
  src/plugin/descriptor.cpp
  src/plugin/error.cpp
  src/plugin/learned_detector.cpp
  src/plugin/params.cpp
  src/plugin/registry.cpp
  src/results/metrics.cpp
  src/results/report.cpp
  src/results/results.cpp
  src/results/roc.cpp
  src/results/run_record.cpp
  src/run/execute.cpp
  src/run/experiment.cpp
  src/run/interrupt.cpp
  src/run/merge.cpp
  src/run/parallel.cpp
  src/run/part.cpp
  src/run/plan.cpp
  src/run/studies/attack_ablation.cpp
  src/run/studies/detector_evaluation.cpp
  src/run/studies/paradigm.cpp
  src/run/studies/studies.cpp)
add_library(advpr::core ALIAS advpr_core)
# Matching rounds every product and sum on its own, whatever -march a user
# builds with, so the batched and the per-query paths agree bit for bit.
set_source_files_properties(src/match/matching.cpp src/match/perturbed_batch.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>")
set_target_properties(advpr_core PROPERTIES OUTPUT_NAME advpr_core VERSION ${PROJECT_VERSION} SOVERSION 0
  EXPORT_NAME core)
# Kernel-only headers sit beside their sources: "config/yaml_reader.hpp".
target_include_directories(advpr_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(advpr_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Only the record writer sees the commit: a new commit recompiles one file (and keeps ccache warm).
set_source_files_properties(src/results/run_record.cpp PROPERTIES COMPILE_DEFINITIONS ADVPR_GIT_HASH="${ADVPR_GIT_HASH}")
target_link_libraries(advpr_core
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_ml fmt::fmt
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json Boost::filesystem ${CMAKE_DL_LIBS} Threads::Threads)
target_include_directories(advpr_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# OpenCV's codecs in a module of their own, loaded on first use (advpr/image_io.hpp):
# linking them into the kernel cost every run 0.17 s of start-up.
add_library(advpr_image_codecs MODULE src/codecs/image_codecs_module.cpp)
target_link_libraries(advpr_image_codecs PRIVATE opencv_core opencv_imgcodecs)
target_include_directories(advpr_image_codecs SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(advpr_image_codecs PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden)
add_dependencies(advpr_core advpr_image_codecs)

install(FILES ${PROJECT_BINARY_DIR}/include/advpr/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/advpr)
# report.py sits where the installed layout has it, so the build tree works alike.
configure_file(${PROJECT_SOURCE_DIR}/tools/report.py ${PROJECT_BINARY_DIR}/share/advpr/tools/report.py COPYONLY)
