find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(advpr_bench_matching matching_bench.cpp)
  target_link_libraries(advpr_bench_matching PRIVATE advpr::core benchmark::benchmark benchmark::benchmark_main)
  # ROC-AUC, average precision and their bootstraps (bench/detector_metrics_vs_sklearn.py).
  add_executable(advpr_bench_roc roc_bench.cpp)
  target_link_libraries(advpr_bench_roc PRIVATE advpr::core benchmark::benchmark benchmark::benchmark_main)
else()
  message(STATUS "Google Benchmark not found: bench/matching_bench.cpp and roc_bench.cpp are not built (apt-get install libbenchmark-dev)")
endif()

add_executable(advpr_bench_descriptor descriptor_bench.cpp)
target_link_libraries(advpr_bench_descriptor PRIVATE advpr::core)
# Gradient (and other image) attacks per second through the plugin (bench/gradient_attack_throughput.py).
add_executable(advpr_bench_attack attack_bench.cpp)
target_link_libraries(advpr_bench_attack PRIVATE advpr::core)
# The live pipeline's per-frame latency and a Python detector's overhead (docs/performance.md).
add_executable(advpr_bench_live live_latency.cpp)
target_link_libraries(advpr_bench_live PRIVATE advpr::core)
# Claxton et al.'s MLP: training time and per-step scoring cost (bench/integrity_mlp_vs_torch.py).
add_executable(advpr_bench_integrity_mlp integrity_mlp_bench.cpp)
target_link_libraries(advpr_bench_integrity_mlp PRIVATE advpr::core)
