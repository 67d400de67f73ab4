#!/usr/bin/env bash
# `advpr stream` (issue 25): the live pipeline on the default experiment's
# synthetic route, frames from a folder and from paths on standard input,
# against --batch (the query traverse as a run's descriptor stage and
# reference index see it): the same reference, estimate, flag and state at
# every frame. Refusals: a simulated detector (ground truth), an unreadable
# video, a method that does not exist. (tests/live_pipeline_test.cpp streams
# a Gardens Point video.)
# usage: live_stream.sh ADVPR SOURCE_DIR
set -euo pipefail
advpr=$(realpath "$1"); src=$(realpath "$2")
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export ADVPR_PLUGIN_INDEX="$work/index" ADVPR_ROUTE="$work/route"
fail() { echo "FAIL: $*"; exit 1; }
"$advpr" generate-route "$work/route" frames=90 > /dev/null
# --help says what the estimate is before the robot's first fix (issue 42, finding 8).
"$advpr" stream --help | tr '\n' ' ' | grep -q "before any fix (scenario.start: unknown)" || fail "stream --help: the estimate before a fix"
common=(cache_dir="$work/cache" --descriptor hog-64x48)
# A real detector in the live manifest: temporal consistency with the probing navigator.
methods='methods=[{name: temporal, detector: {plugin: temporal_consistency, params: {tolerance: 3}}, navigator: {plugin: probing, params: {threshold: 2, probe_length: 3}}}]'
"$advpr" stream "$src/experiments/default.yaml" --batch "${common[@]}" "$methods" > "$work/batch.jsonl" 2> "$work/log.txt" \
  || { cat "$work/log.txt"; fail "stream --batch"; }
"$advpr" stream "$src/experiments/default.yaml" --input "$work/route/query" "${common[@]}" "$methods" > "$work/folder.jsonl" 2>/dev/null
ls "$work"/route/query/*.png | "$advpr" stream "$src/experiments/default.yaml" --input - "${common[@]}" "$methods" > "$work/stdin.jsonl" 2>/dev/null
python3 - "$work" <<'PY' || fail "the streamed frames differ from the batch run"
import json, sys
work = sys.argv[1]
def lines(name):
    return [json.loads(l) for l in open(f"{work}/{name}.jsonl")]
batch, folder, stdin = lines("batch"), lines("folder"), lines("stdin")
assert len(batch) == len(folder) == len(stdin) == 90, (len(batch), len(folder), len(stdin))
keys = ("reference", "estimate", "flagged", "state")
for b, f, s in zip(batch, folder, stdin):
    for k in keys:
        assert b[k] == f[k] == s[k], (b["frame"], k, b[k], f[k], s[k])
    assert abs(b["score"] - f["score"]) <= 1e-6 * max(1, abs(b["score"])), (b, f)
    assert f["latency_ms"] > 0
assert any(b["flagged"] for b in batch), "the detector never flagged: the test could not see a flag differ"
assert len({b["state"] for b in batch}) == 2, "the probing navigator never changed state"
print("stream: %d frames, %d flagged, the same as the batch run" % (len(batch), sum(b["flagged"] for b in batch)))
PY
expect_error() {  # expect_error TEXT ARGS...: the command fails and says TEXT
  local text=$1; shift
  if "$advpr" stream "$src/experiments/default.yaml" "$@" > "$work/out.txt" 2>&1; then fail "stream $* succeeded"; fi
  grep -qF -- "$text" "$work/out.txt" || { cat "$work/out.txt"; fail "stream $*: no '$text'"; }
}
expect_error "its detector is simulated" --batch cache_dir="$work/cache" --method aad_50
expect_error "OpenCV cannot open it as a video" --input "$work/none.avi" cache_dir="$work/cache"
expect_error "no method named 'nope'" --batch --method nope
expect_error "give one of --input SOURCE or --batch" cache_dir="$work/cache"
# Numbers are read strictly (issue 41, finding 9): no "unexpected error: stoi", no "-5 means unlimited".
expect_error "--frames '-5': the number of frames to stream is a whole number" --batch --frames -5 cache_dir="$work/cache"
expect_error "--frames 'abc'" --batch --frames abc cache_dir="$work/cache"
expect_error "--advance 'abc': the distance driven between frames is a finite number" --batch --advance abc cache_dir="$work/cache"
expect_error "--advance 'inf'" --batch --advance inf cache_dir="$work/cache"
expect_error "--advance '0x5'" --batch --advance 0x5 cache_dir="$work/cache"  # a C hex float (strtod read 5)
expect_error "--input '99999999999999999999': a camera number is at most 9999" --input 99999999999999999999 cache_dir="$work/cache"
# A stdout that cannot be written fails the stream, by name (it exited 0).
if "$advpr" stream "$src/experiments/default.yaml" --batch "${common[@]}" > /dev/full 2> "$work/full.txt"; then
  fail "stream to /dev/full exited 0"
fi
grep -qF "cannot write to standard output" "$work/full.txt" || { cat "$work/full.txt"; fail "stream to /dev/full: no reason"; }
if "$advpr" stream "$src/experiments/default.yaml" --batch "${common[@]}" >&- 2> "$work/closed.txt"; then
  fail "stream to a closed stdout exited 0"
fi
grep -qF "standard output is not open" "$work/closed.txt" || { cat "$work/closed.txt"; fail "closed stdout: no reason"; }
# A list of paths written with CRLF line ends reads as the same frames.
printf '%s\r\n' $(ls "$work"/route/query/*.png | sed -n 1,3p) | "$advpr" stream "$src/experiments/default.yaml" --input - \
  "${common[@]}" "$methods" > "$work/crlf.jsonl" 2> "$work/crlf.txt" || { cat "$work/crlf.txt"; fail "CRLF path list"; }
[ "$(wc -l < "$work/crlf.jsonl")" = 3 ] || fail "CRLF path list: not 3 frames"
echo "live stream: ok"
