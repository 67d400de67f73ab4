#!/usr/bin/env bash
# Builds the test suite with AddressSanitizer + UndefinedBehaviorSanitizer
# (g++, build-asan/, without the LibTorch-based fgsm plugin, whose tests run
# in the normal build) and runs it. Any sanitizer report fails a test.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DADVPR_SANITIZE=ON -DADVPR_WITH_TORCH=OFF \
  -DADVPR_BUILD_BENCH=OFF >/dev/null
cmake --build build-asan -j"$(nproc)"
# Leak checking is off: OpenCV's and glib's one-time allocations would drown real reports.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# The export tests run Python (PyTorch), not advpr code: the normal build runs them.
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -E "export_parity|exported_descriptors"
