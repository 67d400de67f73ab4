#!/usr/bin/env bash
# Merges an advpr run once its array job has ended, however it ended
# (sbatch --dependency=afterany:<array job>; scripts/slurm/submit.sh does it).
# The last array task to finish merges by itself; this job makes sure. When
# shards are missing (a task cancelled, failed or timed out) it fails naming
# them, their units and why, and prints the command that resubmits exactly
# those tasks with a new merge job.
#SBATCH --job-name=advpr-merge
#SBATCH --output=advpr-merge-%j.log
set -uo pipefail
output=${1:?usage: merge.sbatch OUTPUT_FOLDER}
log=$(mktemp)
"${ADVPR:-advpr}" merge "$output" 2> >(tee "$log" >&2)
status=$?
wait
if [ "$status" -ne 0 ]; then
  shards=$(sed -n 's/^missing shards: \([0-9,]*\) .*/\1/p' "$log" | head -1)
  if [ -n "$shards" ] && [ -n "${ADVPR_RESUBMIT:-}" ]; then
    echo "resubmit the missing shards with:" >&2
    echo "  ADVPR_TASKS=$shards $ADVPR_RESUBMIT" >&2
  fi
fi
rm -f "$log"
exit "$status"
