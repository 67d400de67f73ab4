find_package(GTest REQUIRED)
include(GoogleTest)

# Deliberately bad plugin libraries for the loader and conformance tests.
set(FIXTURE_DIR ${PROJECT_BINARY_DIR}/lib/test-fixtures)
foreach(fixture wrong_abi not_a_plugin duplicate_a duplicate_b broken_attack broken_navigator broken_defence_matcher)
  add_library(fixture_${fixture} MODULE fixtures/${fixture}.cpp)
  target_link_libraries(fixture_${fixture} PRIVATE advpr::core)
  set_target_properties(fixture_${fixture} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${FIXTURE_DIR}
    OUTPUT_NAME ${fixture} PREFIX "lib")
endforeach()

# A plugin that loads fine and fails while running, alone in its folder so a
# manifest can put it on plugin_path.
add_library(fixture_failing_descriptor MODULE fixtures/failing_descriptor.cpp)
target_link_libraries(fixture_failing_descriptor PRIVATE advpr::core)
set_target_properties(fixture_failing_descriptor PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/test-fixtures-runtime
  OUTPUT_NAME failing_descriptor PREFIX "lib")

# Detectors that crash, throw or return NaN inside detect(), on their own
# folder so only the tests that name it load them (tests/plugin_faults.sh).
add_library(fixture_faulty_detectors MODULE fixtures/faulty_detectors.cpp)
target_link_libraries(fixture_faulty_detectors PRIVATE advpr::core)
set_target_properties(fixture_faulty_detectors PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/test-fixtures-faulty
  OUTPUT_NAME faulty_detectors PREFIX "lib")

# Libraries whose registration throws an int / a std::exception, alone in their folder.
foreach(kind int std)
  add_library(fixture_throwing_registration_${kind} MODULE fixtures/throwing_registration.cpp)
  target_link_libraries(fixture_throwing_registration_${kind} PRIVATE advpr::core)
  set_target_properties(fixture_throwing_registration_${kind} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/test-fixtures-registration
    OUTPUT_NAME throwing_registration_${kind} PREFIX "lib")
endforeach()
target_compile_definitions(fixture_throwing_registration_int PRIVATE THROW_INT)
# A library that registers one name twice, beside them.
add_library(fixture_registers_twice MODULE fixtures/registers_twice.cpp)
target_link_libraries(fixture_registers_twice PRIVATE advpr::core)
set_target_properties(fixture_registers_twice PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/test-fixtures-registration OUTPUT_NAME registers_twice PREFIX "lib")

# Libraries that crash while they load, each alone in its folder (it is left out, the others load).
foreach(variant CRASH_SEGV CRASH_THROW ABI_AS_DATA)
  string(TOLOWER ${variant} name)
  add_library(fixture_load_${name} MODULE fixtures/crashing_load.cpp)
  target_link_libraries(fixture_load_${name} PRIVATE advpr::core)
  target_compile_definitions(fixture_load_${name} PRIVATE ${variant})
  set_target_properties(fixture_load_${name} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/test-fixtures-crashing-load OUTPUT_NAME load_${name} PREFIX "lib")
endforeach()

# Attacks that return NaN, a location past the vector or a resized image (tests/plugin_outputs.sh).
add_library(fixture_faulty_attacks MODULE fixtures/faulty_attacks.cpp)
target_link_libraries(fixture_faulty_attacks PRIVATE advpr::core)
set_target_properties(fixture_faulty_attacks PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/test-fixtures-faulty-attacks
  OUTPUT_NAME faulty_attacks PREFIX "lib")

add_executable(advpr_tests
  private_tmpdir.cpp
  adaptive_attack_test.cpp
  run_row_test.cpp
  carson_integrity_test.cpp
  conformance_test.cpp
  dataset_test.cpp
  feature_io_test.cpp
  honest_loop_test.cpp
  study_extension_test.cpp
  plugin_use_test.cpp
  part_check_test.cpp
  manifest_test.cpp
  matching_test.cpp
  metrics_test.cpp
  roc_test.cpp
  detectors_test.cpp
  errors_test.cpp
  paradigm_test.cpp
  defence_matcher_test.cpp
  registry_test.cpp
  attack_source_test.cpp
  square_constraint_test.cpp
  score_descent_test.cpp
  onnx_descriptor_test.cpp
  live_pipeline_test.cpp
  trained_elsewhere_test.cpp)
target_link_libraries(advpr_tests PRIVATE advpr::core yaml-cpp GTest::gtest GTest::gtest_main opencv_videoio)
# Kernel-internal headers (config/manifest_yaml.hpp): the suite tests the kernel's own steps.
target_include_directories(advpr_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_compile_definitions(advpr_tests PRIVATE
  ADVPR_FIXTURE_DIR="${FIXTURE_DIR}"
  ADVPR_REGISTRATION_FIXTURE_DIR="${PROJECT_BINARY_DIR}/lib/test-fixtures-registration"
  ADVPR_CRASHING_LOAD_DIR="${PROJECT_BINARY_DIR}/lib/test-fixtures-crashing-load"
  ADVPR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ADVPR_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
add_dependencies(advpr_tests advpr fixture_failing_descriptor fixture_faulty_detectors fixture_faulty_attacks
  fixture_throwing_registration_int fixture_throwing_registration_std fixture_registers_twice
  fixture_load_crash_segv fixture_load_crash_throw fixture_load_abi_as_data)
# Conformance instances are listed from the plugins on disk at discovery time:
# every plugin is built first (a fresh build once missed attack_image_drift).
get_property(plugin_targets GLOBAL PROPERTY ADVPR_PLUGIN_TARGETS)
add_dependencies(advpr_tests ${plugin_targets})
foreach(fixture wrong_abi not_a_plugin duplicate_a duplicate_b broken_attack broken_navigator broken_defence_matcher)
  add_dependencies(advpr_tests fixture_${fixture})
endforeach()
gtest_discover_tests(advpr_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

add_test(NAME cli_end_to_end
  COMMAND ${CMAKE_COMMAND} -E env bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_end_to_end.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_interrupts
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_interrupts.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_distributed
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_distributed.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR}
          $<IF:$<BOOL:${ADVPR_MPI_FOUND}>,ON,OFF>)
add_test(NAME cluster_workflow
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cluster_workflow.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR})
add_test(NAME slurm_cluster
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm_cluster PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME plugin_outputs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plugin_outputs.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR})
add_test(NAME bad_input
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.sh $<TARGET_FILE:advpr>)
add_test(NAME cli_permissions
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_permissions.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_permissions PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME out_of_tree_plugin
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_plugin.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(out_of_tree_plugin PROPERTIES RUN_SERIAL TRUE)
add_test(NAME oracle_detectors
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/oracle_detectors.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(oracle_detectors PROPERTIES RUN_SERIAL TRUE)
add_test(NAME plugin_faults
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plugin_faults.sh ${PROJECT_BINARY_DIR}/bin/advpr ${PROJECT_SOURCE_DIR})
# No include runs up the kernel's layers; plugins include the plugin API alone (docs/architecture.md).
add_test(NAME layering COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/check_layers.py ${PROJECT_SOURCE_DIR})
# No source file of the kernel, plugins, programs or tools over 400 lines, no function over 60.
add_test(NAME sizes COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/check_sizes.py ${PROJECT_SOURCE_DIR})
add_test(NAME report_fixture
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_fixture.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})

if(ADVPR_HAVE_TORCH)
  find_package(Torch REQUIRED)
  add_executable(advpr_fgsm_tests fgsm_test.cpp image_drift_test.cpp detector_pgd_test.cpp private_tmpdir.cpp)
  target_link_libraries(advpr_fgsm_tests PRIVATE advpr::core ${TORCH_LIBRARIES} GTest::gtest GTest::gtest_main)
  target_include_directories(advpr_fgsm_tests PRIVATE ${PROJECT_SOURCE_DIR}/plugins)
  target_compile_definitions(advpr_fgsm_tests PRIVATE ADVPR_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  add_dependencies(advpr_fgsm_tests advpr_attack_fgsm advpr_attack_image_drift advpr_attack_detector_pgd advpr_descriptor_torchscript
                   advpr_descriptor_onnx advpr_detector_temporal_consistency)
  gtest_discover_tests(advpr_fgsm_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
  # Table I and the epsilon sweep reproduce docs/results.md (issue 27).
  add_test(NAME fgsm_recall
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fgsm_recall.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR})
  set_tests_properties(fgsm_recall PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
  # Claxton et al.'s monitor is built only with LibTorch (its MLP trains there).
  add_executable(advpr_claxton_tests claxton_integrity_test.cpp private_tmpdir.cpp ${PROJECT_SOURCE_DIR}/plugins/detectors/statistical_features.cpp)
  target_link_libraries(advpr_claxton_tests PRIVATE advpr::core yaml-cpp GTest::gtest GTest::gtest_main)
  target_include_directories(advpr_claxton_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src ${PROJECT_SOURCE_DIR}/plugins/detectors)
  add_dependencies(advpr_claxton_tests advpr_detector_claxton_integrity)
  gtest_discover_tests(advpr_claxton_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
endif()

add_test(NAME export_parity COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/export_parity.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(export_parity PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME exported_descriptors
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/exported_descriptors.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR})
set_tests_properties(exported_descriptors PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME defences_matchers
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/defences_matchers.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/../shared)
add_test(NAME image_batches
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/image_batches.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/../shared)

# The longest tests start first (a fresh build directory has no timings for
# ctest to order by): with -j2 the short ones fill the other core meanwhile.
set_tests_properties(exported_descriptors PROPERTIES COST 150)
set_tests_properties(image_batches PROPERTIES COST 90)
set_tests_properties(cli_end_to_end PROPERTIES COST 55)
set_tests_properties(export_parity PROPERTIES COST 25)

add_test(NAME live_stream
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/live_stream.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR})
# ROS (docs/ros.md): bags as traverses, and the node against a real rosmaster; skipped without Debian's ROS packages.
add_test(NAME ros_bags COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros_bags.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR})
add_test(NAME ros_node COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros_node.sh $<TARGET_FILE:advpr>
                               $<IF:$<TARGET_EXISTS:advpr_ros>,$<TARGET_FILE:advpr_ros>,none> ${PROJECT_SOURCE_DIR})
set_tests_properties(ros_bags ros_node PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME vpr_layouts COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vpr_layouts.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR})
if(ADVPR_HAVE_PYTHON)
  add_test(NAME python_plugins
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_plugins.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR}
            ${PROJECT_BINARY_DIR}/lib/advpr/python)
  add_test(NAME python_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_package.sh ${PROJECT_SOURCE_DIR}
                                       ${PROJECT_BINARY_DIR})
  set_tests_properties(python_package PROPERTIES SKIP_RETURN_CODE 77)
endif()
add_test(NAME db_report
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/db_report.sh $<TARGET_FILE:advpr> ${PROJECT_SOURCE_DIR})
set_tests_properties(db_report PROPERTIES SKIP_RETURN_CODE 77)
