# The plugin ABI (advpr/plugin.hpp checks it on load); bump on any change a built plugin would see.
# 2: detector interface v2 (fit/clone, distance rows, odometry, state, image); navigator advances
# 3: defence and place-matcher plugin kinds; ImageAttackContext grows a descriptor oracle (black-box attacks)
# 4: DetectionInput without the query's frame index; ground truth only for usesGroundTruth() detectors
# 5: Attack::imageBatchSize()/attackImages(): image attacks on several queries per call
# 6: detector-aware attacks (Attack::detectorAware/attackAdaptive, advpr/threat_model.hpp);
#    LearnedDetector::trainingTarget()
# 7: fit() always gets the calibration queries and distances (DetectorSetup::calibration_tune)
# 8: LearnedDetector::ownClassifier(): a detector brings its own classifier (OwnClassifier)
# 9: Attack::attackAdaptiveImage, DetectorProbe::probeImage: detector-aware attacks in image space
# 10: AdaptiveAttackContext::replica: a white box's own, uncounted copy of the detector
set(ADVPR_ABI_VERSION 10 PARENT_SCOPE)
set(ADVPR_ABI_VERSION 10)
configure_file(include/advpr/version.hpp.in ${PROJECT_BINARY_DIR}/include/advpr/version.hpp @ONLY)

# advpr::NAME for libadvpr_NAME.so: the plugin API's headers (include/advpr/),
# and the kernel's beside their sources ("config/yaml_reader.hpp") for its own files.
function(advpr_kernel_library name)
  add_library(advpr::${name} ALIAS advpr_${name})
  set_target_properties(advpr_${name} PROPERTIES OUTPUT_NAME advpr_${name} VERSION ${PROJECT_VERSION} SOVERSION 0
    EXPORT_NAME ${name})
  target_include_directories(advpr_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_include_directories(advpr_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_include_directories(advpr_${name} SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
endfunction()

# Two libraries, so that a layering mistake is a link error:
#   advpr_api  -- what plugins link: the ground floor (base/: errors, threads,
#                 interrupts, hashes, atomic files, locks, memory) and the
#                 out-of-line code of the plugin interfaces (api/).
#   advpr_core -- the kernel: manifests, data, registry, matching, the loop,
#                 results and the run stage; links advpr_api.
# Plugins are linked with --no-undefined against advpr_api alone
# (cmake/advprPlugin.cmake): a plugin that calls into the kernel does not link.
add_library(advpr_api SHARED
  src/base/atomic_file.cpp
  src/base/did_you_mean.cpp
  src/base/error.cpp
  src/base/file_lock.cpp
  src/base/hash.cpp
  src/base/interrupt.cpp
  src/base/large_buffers.cpp
  src/base/parallel.cpp
  src/base/process.cpp
  src/base/signal_stack.cpp
  src/api/defence.cpp
  src/api/descriptor.cpp
  src/api/feature_io.cpp
  src/api/image_io.cpp
  src/api/learned_detector.cpp
  src/api/location_attack.cpp
  src/api/model_checks.cpp
  src/api/params.cpp
  src/api/platt_scaling.cpp
  src/api/preprocessing.cpp)
advpr_kernel_library(api)
target_link_libraries(advpr_api
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_ml fmt::fmt
  PRIVATE Boost::filesystem ${CMAKE_DL_LIBS} Threads::Threads)

add_library(advpr_core SHARED
  src/run/attack_grid.cpp
  src/config/manifest.cpp
  src/config/manifest_load.cpp
  src/config/manifest_sections.cpp
  src/config/stage_inputs.cpp
  src/config/sweep.cpp
  src/config/yaml_reader.cpp
  src/data/bag_traverse.cpp
  src/data/dataset.cpp
  src/data/synthetic.cpp
  src/describe/defend.cpp
  src/describe/run_inputs.cpp
  src/loop/ablation.cpp
  src/loop/attack_match.cpp
  src/loop/detector_evaluation.cpp
  src/loop/detector_stage.cpp
  src/loop/detector_training.cpp
  src/loop/training_environments.cpp
  src/loop/example_builder.cpp
  src/loop/paradigm.cpp
  src/loop/memory_probe.cpp
  src/loop/trial.cpp
  src/loop/trial_metric.cpp
  src/loop/trial_record.cpp
  src/loop/world.cpp
  src/match/kernels_avx2.cpp
  src/match/kernels_avx512.cpp
  src/match/matching.cpp
  src/match/perturbed_batch.cpp
  src/plugin/call_guard.cpp
  src/plugin/elf_check.cpp
  src/plugin/load_probe.cpp
  src/plugin/plugin_index.cpp
  src/conformance/adaptive_attack.cpp
  src/conformance/attack.cpp
  src/conformance/common.cpp
  src/conformance/defence.cpp
  src/conformance/descriptor.cpp
  src/conformance/detector.cpp
  src/conformance/matcher.cpp
  src/conformance/navigator.cpp
  src/conformance/suite.cpp
  src/plugin/plugin_use.cpp
  src/plugin/registry.cpp
  src/metrics/metrics.cpp
  src/results/report.cpp
  src/results/detector_evaluation_files.cpp
  src/results/results.cpp
  src/metrics/roc.cpp
  src/record/run_record.cpp
  src/run/execute.cpp
  src/run/experiment.cpp
  src/run/merge.cpp
  src/run/merge_shards.cpp
  src/run/part.cpp
  src/run/part_check.cpp
  src/run/output_folder.cpp
  src/run/unit_queue.cpp
  src/run/plan.cpp
  src/run/studies/attack_ablation.cpp
  src/run/studies/detector_evaluation.cpp
  src/run/studies/paradigm.cpp
  src/run/studies/studies.cpp
  src/live/live_pipeline.cpp
  src/db/result_csv.cpp
  src/db/results_db.cpp
  src/db/run_row.cpp
  src/db/schema.cpp
  src/db/sqlite.cpp)
advpr_kernel_library(core)
# The kernel's headers live beside their sources ("config/manifest.hpp"): the
# in-tree tools (apps, tests, bench, fuzz, the Python door) include them;
# they are not installed (include/advpr/ is the plugin API alone).
target_include_directories(advpr_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
# Matching rounds every product and sum on its own, whatever -march a user
# builds with, so the batched and the per-query paths agree bit for bit.
set_source_files_properties(src/match/matching.cpp src/match/perturbed_batch.cpp src/match/kernels_avx2.cpp
  src/match/kernels_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>")
# Only the record writer sees the commit: a new commit recompiles one file (and keeps ccache warm).
set_source_files_properties(src/record/run_record.cpp PROPERTIES COMPILE_DEFINITIONS ADVPR_GIT_HASH="${ADVPR_GIT_HASH}")
target_link_libraries(advpr_core
  PUBLIC advpr_api
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json SQLite::SQLite3 Boost::filesystem ${CMAKE_DL_LIBS} Threads::Threads)

# OpenCV's codecs in a module of their own, loaded on first use (advpr/image_io.hpp):
# linking them into the kernel cost every run 0.17 s of start-up.
add_library(advpr_image_codecs MODULE src/codecs/image_codecs_module.cpp)
target_link_libraries(advpr_image_codecs PRIVATE opencv_core opencv_imgcodecs)
target_include_directories(advpr_image_codecs SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(advpr_image_codecs PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden)
add_dependencies(advpr_api advpr_image_codecs)

# ROS 1 bags as traverses (data/bag_traverse.hpp), in a module of its own loaded when a manifest names a bag:
# built where Debian's ROS packages are (librosbag-dev, libsensor-msgs-dev, libnav-msgs-dev), left out otherwise.
option(ADVPR_WITH_ROS "Read ROS bags and build the advpr_ros node where Debian's ROS 1 packages are found" ON)
if(ADVPR_WITH_ROS)
  find_path(ADVPR_ROSBAG_INCLUDE rosbag/view.h)
  find_path(ADVPR_ROS_MSGS_INCLUDE NAMES nav_msgs/Odometry.h sensor_msgs/CompressedImage.h)
  # rosbag/bag.h includes <pluginlib/class_loader.hpp>, which Debian installs one folder down, as it does
  # what that includes in turn (class_loader, rcpputils, rcutils, ament_index_cpp).
  find_path(ADVPR_PLUGINLIB_INCLUDE pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
  foreach(dep class_loader rcpputils rcutils ament_index_cpp)
    find_path(ADVPR_ROS_INCLUDE_${dep} ${dep} PATH_SUFFIXES ${dep})
    list(APPEND ADVPR_PLUGINLIB_INCLUDE ${ADVPR_ROS_INCLUDE_${dep}})
  endforeach()
  foreach(lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge)
    find_library(ADVPR_ROS_LIB_${lib} ${lib})
    list(APPEND ADVPR_ROSBAG_LIBS ${ADVPR_ROS_LIB_${lib}})
  endforeach()
  if(ADVPR_ROSBAG_INCLUDE AND ADVPR_ROS_MSGS_INCLUDE AND ADVPR_PLUGINLIB_INCLUDE AND ADVPR_ROS_LIB_rosbag_storage AND ADVPR_ROS_LIB_rostime
     AND ADVPR_ROS_LIB_roscpp_serialization AND ADVPR_ROS_LIB_cpp_common AND ADVPR_ROS_LIB_console_bridge)
    set(ADVPR_HAVE_ROSBAG ON PARENT_SCOPE)
    add_library(advpr_rosbag MODULE src/data/rosbag_module.cpp)
    target_link_libraries(advpr_rosbag PRIVATE advpr_api ${ADVPR_ROSBAG_LIBS} Boost::filesystem)
    target_include_directories(advpr_rosbag PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_include_directories(advpr_rosbag SYSTEM PRIVATE ${ADVPR_ROSBAG_INCLUDE} ${ADVPR_ROS_MSGS_INCLUDE}
                                                              ${ADVPR_PLUGINLIB_INCLUDE})
    set_target_properties(advpr_rosbag PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden)
    add_dependencies(advpr_core advpr_rosbag)
    install(TARGETS advpr_rosbag LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
    message(STATUS "advpr: ROS bags readable (librosbag found)")
  else()
    message(STATUS "advpr: librosbag not found -- ROS bag traverses and advpr_ros are left out "
                   "(scripts/install-deps.sh installs Debian's ROS packages)")
  endif()
endif()

install(FILES ${PROJECT_BINARY_DIR}/include/advpr/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/advpr)
# report.py sits where the installed layout has it, so the build tree works alike.
foreach(page report.py report_pages.py report_detectors.py db_report.py)
  configure_file(${PROJECT_SOURCE_DIR}/tools/${page} ${PROJECT_BINARY_DIR}/share/advpr/tools/${page} COPYONLY)
endforeach()
