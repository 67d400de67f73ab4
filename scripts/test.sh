#!/usr/bin/env bash
# Builds (if needed) and runs every test. Tests needing ../shared skip with a message where it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
