#!/usr/bin/env bash
# Builds the test suite with AddressSanitizer + UndefinedBehaviorSanitizer
# (g++, build-asan/, without the LibTorch-based plugins and the benchmarks,
# whose code the normal build tests) and runs it. Any sanitizer report fails
# a test. -O1 -g1: half the compile time of -O2 -g; reports keep function
# names and line numbers.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/compiler-cache.sh
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
  -DADVPR_SANITIZE=ON -DADVPR_WITH_TORCH=OFF -DADVPR_BUILD_BENCH=OFF "${launcher[@]}" >/dev/null
cmake --build build-asan -j"$(nproc)"
# Leak checking is off: OpenCV's and glib's one-time allocations would drown real reports.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# The export tests run Python (PyTorch), not advpr code; out_of_tree_plugin
# builds a plugin with CMake and slurm_cluster drives SLURM's daemons: the
# normal build runs them, and what advpr code they reach, other tests reach here.
# LivePipeline.Cnn describes 600 Gardens Point frames with SqueezeNet (minutes under
# ASan); LivePipeline's HOG test runs the same pipeline code. cluster_workflow
# (51 s under ASan) drives shards, locks and resumes through the CLI: the
# plan, part and merge code it reaches, cli_distributed and cli_interrupts reach here.
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" \
  -E "export_parity|exported_descriptors|out_of_tree_plugin|slurm_cluster|cluster_workflow|LivePipeline.Cnn"
