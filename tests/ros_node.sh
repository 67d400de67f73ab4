#!/usr/bin/env bash
# advpr_ros against a real rosmaster and `rosbag play` (issue 43, docs/ros.md):
# the node runs the live pipeline of a manifest (temporal consistency and the
# probing navigator on the synthetic route, recorded as bags by
# tools/make_test_bag.py) on the camera and odometry topics of the played
# query bag; `rosbag record` keeps what it publishes. Frame for frame, its
# ~result matches `advpr stream` on the same frames (the bag's images
# unpacked, the distance driven from its odometry): reference, VPR position,
# estimate, flag, score and state; ~pose, ~flagged and ~decision carry the
# same. Prints the node's own time per frame beside the pipeline's. Stops
# everything it started; skips, saying why, without the ROS packages.
# usage: ros_node.sh ADVPR ADVPR_ROS|none SOURCE_DIR
# ROS_NODE_REFERENCE and ROS_NODE_QUERY (folders of *.jpg) and
# ROS_NODE_DESCRIPTOR (a descriptor entry) run it on other frames instead
# (bench/ros_node_latency.sh: Gardens Point with SqueezeNet-GeM).
set -euo pipefail
advpr=$(realpath "$1"); node=$2; src=$(realpath "$3")
py=/usr/bin/python3
[ "$node" != none ] && [ -x "$node" ] || { echo "skip: advpr_ros was not built (libroscpp-dev, librosbag-dev: scripts/install-deps.sh)"; exit 77; }
for tool in rosmaster rosbag rostopic; do
  command -v "$tool" > /dev/null || { echo "skip: $tool not installed (apt-get install ros-core python3-rosbag)"; exit 77; }
done
work=$(mktemp -d)
pids=()
cleanup() {  # SIGINT (as roslaunch stops a node), then SIGKILL for what is still there after a second
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  for _ in $(seq 10); do kill -0 "${pids[@]}" 2>/dev/null || break; sleep 0.1; done
  { for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; wait "$p"; done; } 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in node master record; do echo "--- $f.log"; tail -15 "$work/$f.log" 2>/dev/null; done; exit 1; }
port=$("$py" -c "import socket; s = socket.socket(); s.bind(('127.0.0.1', 0)); print(s.getsockname()[1])")
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_HOME="$work/ros" ROS_LOG_DIR="$work/ros/log" ROS_IP=127.0.0.1
export ADVPR_PLUGIN_INDEX="$work/index"
mkdir -p "$ROS_HOME"

if [ -n "${ROS_NODE_QUERY:-}" ]; then
  reference=$ROS_NODE_REFERENCE query=$ROS_NODE_QUERY glob='*.jpg' spacing=2.0 tolerance=5
else
  "$advpr" generate-route "$work/route" frames=60 > /dev/null
  reference=$work/route/reference query=$work/route/query glob='*.png' spacing=1.0 tolerance=2.5
fi
frames=$(find "$query" -maxdepth 1 -name "$glob" | wc -l)
descriptor=${ROS_NODE_DESCRIPTOR:-"{plugin: hog, name: hog-64x48, params: {width: 64, height: 48, cell: 8}}"}
"$py" "$src/tools/make_test_bag.py" "$reference" "$work/ref.bag" --glob "$glob" --spacing "$spacing" > /dev/null
"$py" "$src/tools/make_test_bag.py" "$query" "$work/query.bag" --glob "$glob" --spacing "$spacing" --side 0.3 \
  --compressed > /dev/null
cat > "$work/live.yaml" <<YAML
base: [$src/experiments/default.yaml]
name: live-route-bag
dataset:
  name: route-bag
  reference: {images: null, glob: null, bag: ref.bag}
  query: {images: null, glob: null, bag: query.bag, image_topic: /camera/image_raw/compressed, odometry_topic: /odom}
  positions: {from: bag, unit: m, pattern: null}
  tolerance: $tolerance
cache_dir: $work/cache
descriptors: [$descriptor]
methods:
  - {name: temporal, detector: {plugin: temporal_consistency, params: {tolerance: 3}},
     navigator: {plugin: probing, params: {threshold: 2, probe_length: 3}}}
YAML

rosmaster --core -p "$port" > "$work/master.log" 2>&1 & pids+=($!)
for _ in $(seq 100); do rostopic list > /dev/null 2>&1 && break; sleep 0.1; done
rostopic list > /dev/null 2>&1 || fail "rosmaster did not come up on port $port"
# Through the launch file, as a user starts it: a ROS package of the build's node, package.xml and advpr.launch.
mkdir -p "$work/pkg/advpr"
ln -s "$(realpath "$node")" "$work/pkg/advpr/advpr_ros"
ln -s "$src/apps/ros/package.xml" "$src/apps/ros/advpr.launch" "$work/pkg/advpr/"
ROS_PACKAGE_PATH="$work/pkg" roslaunch advpr advpr.launch manifest:="$work/live.yaml" \
  image_topic:=/camera/image_raw/compressed odometry_topic:=/odom > "$work/node.log" 2>&1 & pids+=($!)
for _ in $(seq 600); do grep -q "advpr_ros: ready" "$work/node.log" && break; sleep 0.1; done
grep -q "advpr_ros: ready" "$work/node.log" || fail "advpr_ros did not get ready"
rosbag record -O "$work/out.bag" /advpr/result /advpr/pose /advpr/vpr_pose /advpr/flagged /advpr/decision /advpr/estimate \
  __name:=advpr_test_record \
  > "$work/record.log" 2>&1 & pids+=($!)
# Read whole, then matched: `rostopic info | grep -q` fails under pipefail when grep stops reading first.
# `rostopic echo -n FRAMES` ends once the node has published every frame's result: then the record is complete.
rostopic echo -n "$frames" /advpr/result __name:=advpr_test_echo > "$work/echo.txt" 2>&1 & echo_pid=$!; pids+=($echo_pid)
subscribed() {
  local info; info=$(rostopic info /advpr/result 2>/dev/null || true)
  [[ $info == *advpr_test_record* && $info == *advpr_test_echo* ]]
}
for _ in $(seq 300); do subscribed && break; sleep 0.1; done
subscribed || fail "rosbag record and rostopic echo did not subscribe"
rosbag play -q -r 4 "$work/query.bag" > "$work/play.log" 2>&1 || fail "rosbag play"
for _ in $(seq 600); do kill -0 "$echo_pid" 2>/dev/null || break; sleep 0.1; done
kill -0 "$echo_pid" 2>/dev/null && fail "the node published fewer than $frames results within 60 s of the play's end"
sleep 0.5  # rosbag record has the last messages too
kill -INT "${pids[2]}"; wait "${pids[2]}" 2>/dev/null || true  # rosbag record closes its bag on SIGINT
nodes=$(rosnode list 2>/dev/null || true)
grep -qx /advpr <<< "$nodes" || fail "advpr_ros ended during the play"

# The same frames through advpr stream: the unpacked query images, the distance driven between them.
unpacked=$(ls -d "$work"/cache/bags/query-*/ | head -1)
"$py" - "$unpacked/odometry.csv" > "$work/driven.txt" <<'PY'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print(0)
for a, b in zip(rows, rows[1:]):
    print(repr(math.hypot(float(b["x"]) - float(a["x"]), float(b["y"]) - float(a["y"]))))
PY
"$advpr" stream "$work/live.yaml" --input "$unpacked" --odometry "$work/driven.txt" > "$work/stream.jsonl" 2> "$work/stream.log" \
  || { cat "$work/stream.log"; fail "advpr stream on the unpacked bag"; }
"$py" - "$work" "$frames" <<'PY' || fail "the node's output differs from advpr stream"
import json, math, statistics, sys
import rosbag
work, frames = sys.argv[1], int(sys.argv[2])
topics = {}
for topic, msg, _ in rosbag.Bag(f"{work}/out.bag").read_messages():
    topics.setdefault(topic, []).append(msg)
node = [json.loads(m.data) for m in topics["/advpr/result"]]
stream = [json.loads(l) for l in open(f"{work}/stream.jsonl")]
assert len(node) == len(stream) == frames, (len(node), len(stream), frames)
for n, s in zip(node, stream):
    for k in ("reference", "reference_name", "flagged", "state"):
        assert n[k] == s[k], (s["frame"], k, n[k], s[k])
    for k in ("position", "estimate", "score", "distance"):
        a, b = n[k], s[k]
        assert (a is None) == (b is None) and (a is None or abs(a - b) <= 1e-9 * max(1.0, abs(b))), (s["frame"], k, a, b)
assert [m.data for m in topics["/advpr/flagged"]] == [s["flagged"] for s in stream]
assert [m.data for m in topics["/advpr/decision"]] == [s["state"] for s in stream]
estimates = [m.data for m in topics["/advpr/estimate"]]
assert all((s["estimate"] is None and math.isnan(e)) or e == s["estimate"] for e, s in zip(estimates, stream))
# ~vpr_pose is the matched reference's pose, ~pose the estimate's point on the reference trajectory: the same
# where the detector accepted the fix (the estimate is the VPR position), elsewhere not.
poses, places = topics["/advpr/pose"], topics["/advpr/vpr_pose"]
assert len(places) == frames and len(poses) == sum(s["estimate"] is not None for s in stream), (len(poses), len(places))
assert all(p.header.frame_id == "map" for p in poses + places)
xy = lambda m: (m.pose.position.x, m.pose.position.y)
accepted = [i for i, s in enumerate(stream) if s["estimate"] == s["position"]]
assert accepted and all(max(abs(a - b) for a, b in zip(xy(poses[i]), xy(places[i]))) < 1e-9 for i in accepted)
moved = [i for i, s in enumerate(stream) if s["flagged"] and abs(s["estimate"] - s["position"]) > 1.0]
assert all(max(abs(a - b) for a, b in zip(xy(poses[i]), xy(places[i]))) > 0.5 for i in moved), "a rejected fix's pose"
assert any(s["flagged"] for s in stream) and len({s["state"] for s in stream}) == 2, "no flag or state change to compare"
median = lambda key, rows=node: statistics.median(r[key] for r in rows)
own = statistics.median(n["node_ms"] - n["latency_ms"] - n["decode_ms"] for n in node)
print(f"advpr_ros: {frames} frames, {sum(s['flagged'] for s in stream)} flagged, the same as advpr stream; median per "
      f"frame: pipeline {median('latency_ms'):.3f} ms in the node, {median('latency_ms', stream):.3f} ms in advpr "
      f"stream; decoding the message {median('decode_ms'):.3f} ms; the node's own (odometry, JSON) {own:.3f} ms")
PY
