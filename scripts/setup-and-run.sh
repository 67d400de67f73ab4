#!/usr/bin/env bash
# Fresh machine to results: installs dependencies, builds, generates the
# synthetic route and runs the bundled default experiment (results/default).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./build/bin/advpr generate-route results/synthetic-route
./build/bin/advpr run experiments/default.yaml "$@"
