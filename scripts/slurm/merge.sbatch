#!/usr/bin/env bash
# Merges the shards of an advpr run once the array job has finished
# (sbatch --dependency=afterok:<array job>). The last array task to finish
# merges by itself; this job makes sure, and fails naming any missing parts.
#SBATCH --job-name=advpr-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=advpr-merge-%j.log
set -euo pipefail
output=${1:?usage: merge.sbatch OUTPUT_FOLDER}
exec "${ADVPR:-advpr}" merge "$output"
