#!/usr/bin/env bash
# Bad command-line input, round two (issue 28): each refused with a message
# naming the field and the limit, never a crash, an overflow or "unexpected error".
set -euo pipefail
advpr=$1
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
refused() {  # PATTERN COMMAND...: fails with status 1 (not a signal) and PATTERN on stderr
  local pattern=$1; shift
  set +e; "$@" >/dev/null 2>"$work/err"; local status=$?; set -e
  [ "$status" -eq 1 ] || { echo "FAIL: '$*' exited $status"; cat "$work/err"; exit 1; }
  grep -qF -- "$pattern" "$work/err" || { echo "FAIL: '$*': stderr lacks '$pattern'"; cat "$work/err"; exit 1; }
  grep -q "unexpected error" "$work/err" && { echo "FAIL: '$*': unexpected error"; cat "$work/err"; exit 1; }
  return 0
}
refused "needs a whole number from 0 to 1000000" "$advpr" generate-route "$work/r" frames=400000000
refused "needs a whole number from 0 to 1000000" "$advpr" generate-route "$work/r" frames=99999999999999999999
refused "needs a whole number from 0 to 1000000" "$advpr" generate-route "$work/r" frames=abc
refused "needs a whole number from 0 to 1000000" "$advpr" generate-route "$work/r" frames=-5
refused "needs a whole number" "$advpr" generate-route "$work/r" seed=1x
refused "synthetic route needs >= 2 frames" "$advpr" generate-route "$work/r" frames=1
# Output folders advpr must not own: the filesystem root and the home folder (issue 28: output=/ wrote results into /).
"$advpr" generate-route "$work/route" frames=20 >/dev/null
export ADVPR_ROUTE="$work/route"
src=$(cd "$(dirname "$0")/.." && pwd)
refused "that is the filesystem root" "$advpr" run "$src/experiments/default.yaml" trials=1 report=false output=/
refused "that is your home folder" env HOME="$work/home" "$advpr" run "$src/experiments/default.yaml" trials=1 \
  report=false "cache_dir=$work/cache" "output=$work/home/."
echo "bad input: all refused clearly"
