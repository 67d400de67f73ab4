#!/usr/bin/env bash
# ROS bags as traverses (issue 43, docs/ros.md): a bag written by
# tools/make_test_bag.py from a folder of frames -- raw images for the
# reference, the files' JPEG/PNG bytes on a /compressed topic for the query,
# poses and drifting odometry at 20 Hz on their own clock, a trajectory in
# metres -- runs the paradigm from a manifest with errors in metres, and
# gives the same clean Recall@1 as the folder it came from: on the synthetic
# route always, on Gardens Point where ../shared is. The recorded odometer
# (scenario.odometry.source: recorded) is the bag's, not the drift model's.
# A bag without the topic, with the wrong type on it, with poses too far from
# a frame, or a file that is no bag, is an error naming the bag and the fix.
# usage: ros_bags.sh ADVPR SOURCE_DIR
set -euo pipefail
advpr=$(realpath "$1"); src=$(realpath "$2")
py=/usr/bin/python3
"$py" -c "import rosbag, sensor_msgs.msg, nav_msgs.msg, geometry_msgs.msg" 2>/dev/null \
  || { echo "skip: Debian's python3-rosbag and message packages are not installed (scripts/install-deps.sh)"; exit 77; }
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export ADVPR_PLUGIN_INDEX="$work/index" ADVPR_ROUTE="$work/route"
fail() { echo "FAIL: $*"; exit 1; }
"$advpr" generate-route "$work/route" frames=80 > /dev/null
bag() { "$py" "$src/tools/make_test_bag.py" "$@" > /dev/null; }
bag "$work/route/reference" "$work/ref.bag" --glob '*.png' --spacing 1.0
bag "$work/route/query" "$work/query.bag" --glob '*.png' --spacing 1.0 --side 0.3 --compressed
cat > "$work/route-bag.yaml" <<YAML
base: [$src/experiments/default.yaml]
name: route-bag
trials: 5
dataset:
  name: route-bag
  reference: {images: null, glob: null, bag: ref.bag}
  query: {images: null, glob: null, bag: query.bag, image_topic: /camera/image_raw/compressed, odometry_topic: /odom}
  positions: {from: bag, unit: m, pattern: null}
  tolerance: 2.5
scenario: {odometry: {source: recorded}}
YAML
if ! "$advpr" validate "$work/route-bag.yaml" cache_dir="$work/cache" > "$work/v.txt" 2>&1; then
  grep -q "built without librosbag" "$work/v.txt" && { echo "skip: $(tail -1 "$work/v.txt")"; exit 77; }
  cat "$work/v.txt"; fail "the bag manifest does not validate"
fi
run() { "$advpr" run "$@" report=false cache_dir="$work/cache" > "$work/$(basename "${2#output=}").log" 2>&1 || { tail -5 "$work/$(basename "${2#output=}").log"; fail "run $1"; }; }
run "$work/route-bag.yaml" output="$work/bag"
run "$src/experiments/default.yaml" output="$work/folder" trials=5
recall() { grep -o "clean Recall@1 [0-9.]*%" "$work/$1.log"; }
[ "$(recall bag)" = "$(recall folder)" ] || { recall bag; recall folder; fail "the bag's clean Recall@1 differs from the folder's"; }
grep -q "along-track error in m" "$work/bag/table2.md" || fail "table2.md of the bag run does not say metres"
grep -q "within 2.5 m" "$work/bag.log" || fail "the tolerance is not in metres"
# The odometer is the bag's: its drift is the same in every trial (the drift model draws one per trial).
"$py" - "$work" <<'PY' || fail "the recorded odometry"
import csv, glob, math, sys
work = sys.argv[1]
rows = list(csv.DictReader(open(glob.glob(f"{work}/cache/bags/query-*/odometry.csv")[0])))
truth = list(csv.DictReader(open(glob.glob(f"{work}/cache/bags/query-*/positions.csv")[0])))
assert len(rows) == len(truth) == 80, (len(rows), len(truth))
path = lambda r: sum(math.hypot(float(b["x"]) - float(a["x"]), float(b["y"]) - float(a["y"])) for a, b in zip(r, r[1:]))
odo, true = path(rows), path(truth)
assert abs(odo - true) > 0.001 * true, ("the odometry does not drift", odo, true)
print(f"route bag: odometer {odo:.2f} m for a true path of {true:.2f} m")
PY
echo "route bag: $(recall bag | tr '\n' ' ')= the folder's"

# Broken bags are named with the fix.
refused() {  # PATTERN MANIFEST-EDIT...
  local pattern=$1; shift
  if "$advpr" validate "$work/route-bag.yaml" cache_dir="$work/cache-bad" "$@" > "$work/bad.txt" 2>&1; then
    fail "a broken bag validated ($*)"
  fi
  grep -qF -- "$pattern" "$work/bad.txt" || { cat "$work/bad.txt"; fail "no '$pattern' for $*"; }
  ! grep -q "unexpected error" "$work/bad.txt" || fail "unexpected error for $*"
}
refused "has no message on '/camera/left'" dataset.reference.image_topic=/camera/left
refused "topic '/odom' carries nav_msgs/Odometry, not sensor_msgs/Image" dataset.reference.image_topic=/odom
refused "must be three different topics of the bag" dataset.query.pose_topic=/camera/image_raw/compressed
refused "more than sync_tolerance 0.001 s" dataset.query.sync_tolerance=0.001
echo "not a bag" > "$work/plain.bag"
refused "cannot read ROS bag '$work/plain.bag'" dataset.reference.bag=plain.bag
refused "positions.from is bag, but this traverse is no bag" "dataset.query={images: $work/route/query, glob: '*.png'}" \
  scenario.odometry.source=simulated
refused "scenario.odometry.source is recorded, but the query traverse recorded no odometry" "dataset.query.odometry_topic=''"
echo "broken bags: each named"

# Gardens Point as bags: the same clean Recall@1 as its folders (the pixels are the same).
gp="${ADVPR_DATA:-$src/../shared/data}/gardenspoint"
if [ ! -d "$gp/day_left" ]; then echo "skip (Gardens Point): $gp not found; set ADVPR_DATA"; exit 0; fi
mkdir -p "$work/bags"
bag "$gp/day_left" "$work/bags/gardenspoint-day_left.bag"
bag "$gp/day_right" "$work/bags/gardenspoint-day_right.bag" --compressed --side 1.5
export ADVPR_BAGS="$work/bags" ADVPR_DATA="${ADVPR_DATA:-$src/../shared/data}"
descriptors='descriptors=[{plugin: hog, name: hog-64x32, params: {width: 64, height: 32, cell: 8}}]'
run "$src/experiments/table2-gardenspoint-bag.yaml" output="$work/gp-bag" trials=3 "$descriptors"
run "$src/experiments/table2-gardenspoint.yaml" output="$work/gp-folder" trials=3 "$descriptors"
[ "$(recall gp-bag)" = "$(recall gp-folder)" ] || { recall gp-bag; recall gp-folder; fail "Gardens Point: the bag's Recall@1 differs"; }
echo "Gardens Point bag: $(recall gp-bag) = the folders'"
