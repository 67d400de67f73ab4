#!/usr/bin/env bash
# Issue 14: an image folder the user cannot list gives an error naming the
# folder and the fix, not "unexpected error: filesystem error". Root reads
# everything, so the check runs as 'nobody' (skipped where that is impossible).
set -euo pipefail
advpr=$1; src=$2
if [ "$(id -u)" -ne 0 ] || ! command -v setpriv >/dev/null || ! id nobody >/dev/null 2>&1; then
  echo "skip: needs root, setpriv and a 'nobody' user to drop privileges"; exit 77
fi
work=$(mktemp -d); trap 'chmod -R u+rwx "$work"; rm -rf "$work"' EXIT
chmod 755 "$work"
"$advpr" generate-route "$work/route" frames=40 >/dev/null
chmod -R a+rX "$work/route"
chmod 000 "$work/route/reference"
set +e
ADVPR_ROUTE="$work/route" setpriv --reuid=65534 --regid=65534 --clear-groups \
  "$advpr" validate "$src/experiments/default.yaml" >/dev/null 2>"$work/err"
status=$?
set -e
[ "$status" -eq 1 ] || { echo "exit $status, expected 1"; cat "$work/err"; exit 1; }
grep -q "cannot list image folder '$work/route/reference': Permission denied; make it readable" "$work/err" \
  || { cat "$work/err"; exit 1; }
echo "cli permissions: ok"
