# libFuzzer targets (clang only): configure with -DADVPR_FUZZ=ON and
# CMAKE_CXX_COMPILER=clang++-14; scripts/fuzz.sh does it and runs each.
foreach(target manifest npy feature_csv positions_csv part model db_record)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE advpr::core yaml-cpp)
  target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
