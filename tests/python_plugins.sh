#!/usr/bin/env bash
# Plugins written in Python and `import advpr` (issue 25, docs/python.md):
#  - both examples pass `advpr check-plugin FILE.py`;
#  - a Python detector that raises, or returns NaN, is an error naming the
#    file and line, the plugin, the method, the trial and the step, with the
#    Python traceback; a mistyped parameter gets "did you mean";
#  - helper modules beside plugin files ('_' prefix) are imported, not read
#    as plugins; a navigator and a defence in Python run in the loop;
#  - results are the same bytes for 1 and 2 threads, and from Python;
#  - `import advpr`: run (with overrides), validate, plugins, load;
#  - Table II on Corridor with both examples (skipped without ../shared).
# usage: python_plugins.sh ADVPR SOURCE_DIR PYTHON_DIR
set -euo pipefail
advpr=$(realpath "$1"); src=$(realpath "$2"); pydir=$(realpath "$3")
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export ADVPR_PLUGIN_INDEX="$work/index" PYTHONPATH="$pydir" ADVPR_ROUTE="$work/route"
fail() { echo "FAIL: $*"; exit 1; }

for example in isolation_forest_detector gradient_attack; do
  "$advpr" check-plugin "$src/examples/python/$example.py" > "$work/check.txt" || { cat "$work/check.txt"; fail "$example does not conform"; }
  grep -q ": conforms" "$work/check.txt" || fail "$example: no plugin checked"
done
"$advpr" check-plugin "$src/tests/fixtures/python/uses_helper.py" > "$work/check.txt" || { cat "$work/check.txt"; fail "uses_helper.py"; }
grep -q "navigator py_alternate: conforms" "$work/check.txt" || fail "the navigator importing a helper does not conform"

"$advpr" check-plugin "$src/tests/fixtures/python/image_kinds.py" > "$work/check.txt" || { cat "$work/check.txt"; fail "image_kinds.py"; }
[ "$(grep -c ': conforms' "$work/check.txt")" = 3 ] || { cat "$work/check.txt"; fail "image attack, image defence, matcher"; }

"$advpr" generate-route "$work/route" frames=120 > /dev/null
manifest() {  # manifest NAME DETECTOR_PARAMS -> a small paradigm on the synthetic route with one Python method
  cat > "$work/$1.yaml" <<YAML
base: [$src/experiments/default.yaml]
name: $1
output: $work/out-$1
trials: 3
ablation: {with_paradigm: false}
descriptors: [{plugin: thumbnail, name: thumb, params: {width: 32, height: 24, patch: 4}}]
methods:
  - {name: faulty, detector: {plugin: py_faulty, params: $2}, navigator: {plugin: fixed, params: {state: fast}}}
YAML
}
export ADVPR_PLUGIN_PATH="$src/tests/fixtures/python"

manifest raising "{mode: raise, at: 3}"
if "$advpr" run "$work/raising.yaml" > "$work/raise.txt" 2>&1; then fail "a raising Python detector did not fail the run"; fi
for part in "faulty_detector.py:7" "python detector 'py_faulty'" "raised ValueError in detect()" "deliberate failure at step 3" \
            "method 'faulty'" "descriptor 'thumb'" "step 3" "Traceback (most recent call last)" "_fail_deep"; do
  grep -qF "$part" "$work/raise.txt" || { cat "$work/raise.txt"; fail "the error of a raising detector does not say '$part'"; }
done
grep -qE "trial [0-9]+" "$work/raise.txt" || fail "the error does not name the trial"

manifest nan '{mode: "nan", at: 2}'
if "$advpr" run "$work/nan.yaml" > "$work/nan.txt" 2>&1; then fail "a NaN score did not fail the run"; fi
grep -qF "non-finite score (nan) at step 2" "$work/nan.txt" || { cat "$work/nan.txt"; fail "no non-finite score message"; }
grep -qE "faulty_detector.py:[0-9]+" "$work/nan.txt" || fail "the NaN error does not name the file and line"

manifest typo "{mod: raise}"
if "$advpr" validate "$work/typo.yaml" > "$work/typo.txt" 2>&1; then fail "a mistyped Python parameter validated"; fi
grep -q "did you mean 'mode'" "$work/typo.txt" || { cat "$work/typo.txt"; fail "no 'did you mean' for a Python parameter"; }
"$advpr" plugins detector > "$work/plugins.txt"
grep -A2 "py_faulty" "$work/plugins.txt" | grep -qF "mode (string, default raise one of {raise, nan})" \
  || { grep -A3 py_faulty "$work/plugins.txt"; fail "advpr plugins does not list the Python detector's parameters"; }

# A navigator and a defence written in Python, in the loop; the same bytes for 1 and 2 threads and from Python.
cat > "$work/kinds.yaml" <<YAML
base: [$src/experiments/default.yaml]
name: kinds
trials: 4
ablation: {with_paradigm: false}
descriptors: [{plugin: thumbnail, name: thumb, params: {width: 32, height: 24, patch: 4}, defence: {plugin: py_clip}}]
methods:
  - {name: alternate, navigator: {plugin: py_alternate, params: {period: 4}}}
  - {name: faulty_never, detector: {plugin: py_faulty, params: {at: 100000}}, navigator: {plugin: py_alternate}}
YAML
"$advpr" run "$work/kinds.yaml" output="$work/k1" threads=1 > /dev/null 2>&1 || fail "the Python navigator/defence run failed"
"$advpr" run "$work/kinds.yaml" output="$work/k2" threads=2 > /dev/null 2>&1
cmp "$work/k1/trials.csv" "$work/k2/trials.csv" || fail "Python plugins: trials.csv differs between 1 and 2 threads"
/usr/bin/python3 - "$work" <<'PY' || fail "import advpr"
import sys, advpr
work = sys.argv[1]
r = advpr.run(f"{work}/kinds.yaml", output=f"{work}/k3", threads=2, progress=False)
assert open(f"{work}/k3/trials.csv").read() == open(f"{work}/k1/trials.csv").read(), "from Python: other bytes"
s = r.summary
assert list(s["method"].cat.categories) == ["alternate", "faulty_never"], s["method"].cat.categories
assert (s["metric"] == "mean_error").sum() == 2
t = r.trials
assert sorted(t["trial"].unique()) == [0, 1, 2, 3]
assert advpr.validate(f"{work}/kinds.yaml", ["trials=2"]) == 1
p = advpr.plugins("navigator")
assert "py_alternate" in set(p["name"]), p
# A version, and a Results that renders in Jupyter (issue 42, finding 6).
from advpr import _advpr
assert advpr.__version__ == _advpr.version and advpr.__version__[0].isdigit(), (advpr.__version__, _advpr.version)
page = r._repr_html_()
assert "<table" in page and "alternate" in page and "mean error" in page, page[:300]
# Defaults in their own types (issue 42, finding 5: they were strings).
fixed = advpr.plugins("navigator")
state = {q["name"]: q["default"] for q in fixed[fixed["name"] == "probing"].iloc[0]["params"]}
assert isinstance(state["threshold"], int) and not isinstance(state["threshold"], bool), state
aad = advpr.plugins("detector")
tp = {q["name"]: q["default"] for q in aad[aad["name"] == "simulated_aad"].iloc[0]["params"]}
assert isinstance(tp["tp"], float), tp
assert s["run"].dtype.name == "category" and s["metric"].dtype.name == "category", s.dtypes
assert set(s[s["metric"] == "mean_error"]["attack"]) == {"all"}, set(s["attack"])
try:
    advpr.run(f"{work}/kinds.yaml", **{"methods.alternate.navigator.params.period": 0}, progress=False)
    raise SystemExit("a bad override ran")
except advpr.Error as e:
    assert "period" in str(e), e
# Ctrl-C during a run: it stops at its next safe point and raises KeyboardInterrupt; the next run runs.
import os, signal, threading
threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
try:
    advpr.run(f"{work}/kinds.yaml", output=f"{work}/k-interrupted", trials=20000, progress=False)
    raise SystemExit("the interrupted run finished: make it longer")
except KeyboardInterrupt as e:
    assert "interrupted by SIGINT" in str(e), e
assert advpr.validate(f"{work}/kinds.yaml") == 1
print("import advpr: ok")
PY

# Image space: a Python image attack and image defence in the loop, and a Python matcher that does what
# single-image matching does -- the same trials as the kernel's own nearest neighbour.
cat > "$work/image.yaml" <<YAML
base: [$src/experiments/default.yaml]
name: image
output: $work/image
trials: 3
ablation: {with_paradigm: false}
attacks: {space: image, list: [{plugin: py_black_patch, name: patch}]}
descriptors: [{plugin: thumbnail, name: thumb, params: {width: 32, height: 24, patch: 4}, defence: {plugin: py_quantise, params: {bits: 5}}}]
methods:
  - {name: kernel_nearest, navigator: {plugin: fixed, params: {state: fast}}}
  - {name: python_nearest, matcher: {plugin: py_nearest}, navigator: {plugin: fixed, params: {state: fast}}}
YAML
"$advpr" run "$work/image.yaml" > "$work/image.txt" 2>&1 || { tail "$work/image.txt"; fail "the image-space run with Python plugins"; }
python3 - "$work/image/trials.csv" <<'PY' || fail "the Python matcher differs from single-image matching"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
by = {}
for r in rows:
    by.setdefault(r["method"], {})[(r["descriptor"], r["trial"], r["metric"])] = r["value"]
assert by["kernel_nearest"] == by["python_nearest"], "python_nearest != kernel_nearest"
assert any(k[2] == "attacked_share" and float(v) > 0 for k, v in by["kernel_nearest"].items()), "no attack happened"
PY

# Table II on Corridor with the two examples (scikit-learn detector, PyTorch attack).
if [ -d "$src/../shared/data/corridor" ]; then
  unset ADVPR_PLUGIN_PATH
  "$advpr" run "$src/examples/python/table2-corridor-python.yaml" output="$work/t2" trials=4 > "$work/t2.txt" 2>&1 \
    || { tail -20 "$work/t2.txt"; fail "Table II with the Python examples"; }
  /usr/bin/python3 - "$work/t2" <<'PY' || fail "Table II with the Python examples: results"
import sys, advpr
s = advpr.load(sys.argv[1])
tpr = s[(s.metric == "detector_tpr") & (s.method == "py_forest")]
assert set(tpr.attack) >= {"all", "py-gradient"}, tpr
assert ((tpr.value >= 0) & (tpr.value <= 1)).all()
fpr = s[(s.metric == "detector_fpr") & (s.method == "py_forest")].value
assert len(fpr) == 1 and 0 <= float(fpr.iloc[0]) <= 0.5, fpr
print("Table II with Python plugins: ok", float(fpr.iloc[0]))
PY
else
  echo "../shared/data/corridor is absent: skipping Table II with the Python examples"
fi
# fit() gets the same arrays in a run as in check-plugin (issue 42, finding 1): with needs_distances = False
# a run handed 0-d empty arrays, check-plugin (30, 30) ones; and which rows tune is said.
"$advpr" check-plugin "$src/tests/fixtures/python/shape_checking_detector.py" > "$work/check.txt" 2>&1 \
  || { cat "$work/check.txt"; fail "py_shape_check does not conform"; }
ADVPR_PLUGIN_PATH="$src/tests/fixtures/python" "$advpr" run "$src/experiments/default.yaml" trials=1 report=false \
  "cache_dir=$work/cache" "output=$work/shapes" ablation.with_paradigm=false \
  'methods=[{name: shapes, detector: {plugin: py_shape_check}, navigator: {plugin: fixed, params: {state: fast}}}]' \
  > "$work/shapes.txt" 2>&1 || { tail -20 "$work/shapes.txt"; fail "py_shape_check in a run"; }
grep -q "py_shape_check fit: [0-9]* rows ([0-9]* tune)" "$work/shapes.txt" || { cat "$work/shapes.txt"; fail "fit() never ran"; }

# A parameter default outside its own min/choices is refused when the plugin loads (issue 41, finding 5).
mkdir -p "$work/bad-default"
cat > "$work/bad-default/bad_default.py" <<'PY'
import advpr

@advpr.detector("py_bad_default", params=[advpr.param("mode", "z", choices=["a", "b"], doc="a or b")])
class BadDefault:
    def __init__(self, mode):
        self.mode = mode

    def detect(self, step):
        return False, 0.0
PY
if "$advpr" check-plugin "$work/bad-default/bad_default.py" > "$work/bad.txt" 2>&1; then fail "a default outside its choices loaded"; fi
grep -qF "detector 'py_bad_default' declares a default its own spec refuses (parameter 'mode' = 'z' is not one of: a, b)" \
  "$work/bad.txt" || { cat "$work/bad.txt"; fail "bad default: no reason"; }

# A Python attack's return is checked against the Attack contract (issue 41, finding 5): it was scored as
# if it had changed nothing (None, floats, ...) or re-scored wrongly (duplicates, descending).
for case in "none:returned None" "floats:returned [0.0, 1.0, 2.0]" "matrix:returned [[0, 1], [2, 3]]" \
            "generator:returned <generator" "mask:returned [True, True, True]" \
            "unreported:changed dimension 2" "duplicate:returned locations 1 then 1" \
            "descending:returned locations 2 then 1" "huge:returned index 1099511627776"; do
  mode=${case%%:*}; text=${case#*:}
  if ADVPR_PLUGIN_PATH="$src/tests/fixtures/python" "$advpr" run "$src/experiments/default.yaml" trials=1 report=false \
       "cache_dir=$work/cache" "output=$work/lying-$mode" ablation.with_paradigm=false \
       "attacks.list=[{plugin: py_lying, name: lying, params: {mode: $mode}}]" > "$work/lying.txt" 2>&1; then
    fail "a Python attack returning '$mode' was scored"
  fi
  grep -qF -- "$text" "$work/lying.txt" || { tail -5 "$work/lying.txt"; fail "lying attack '$mode': no '$text'"; }
done
echo "python attacks: every lying return refused"

# advpr stream owns its standard output (issue 41, finding 9): a plugin's print() goes to the log.
ADVPR_PLUGIN_PATH="$src/tests/fixtures/python" "$advpr" stream "$src/experiments/default.yaml" --batch --frames 5 cache_dir="$work/cache" \
  'methods=[{name: noisy, detector: {plugin: py_noisy}, navigator: {plugin: fixed, params: {state: fast}}}]' \
  > "$work/noisy.jsonl" 2> "$work/noisy.log" || { cat "$work/noisy.log"; fail "stream with a printing plugin"; }
grep -q "noise from a plugin" "$work/noisy.log" || fail "the plugin's print() is not in the log"
python3 -c "import json, sys; rows = [json.loads(l) for l in open(sys.argv[1])]; assert len(rows) == 5, len(rows)" \
  "$work/noisy.jsonl" || { head -3 "$work/noisy.jsonl"; fail "a plugin's print() reached the JSON lines"; }
# Each plugin folder is its own namespace, its helpers part of the inputs, and a plugin cannot end or fork
# advpr (issue 41, finding 5): two folders with a _common.py each get their own; editing a helper makes a
# finished run stale; os._exit() fails the run by name; a child a plugin forks ends when it returns to advpr.
for side in flags:True quiet:False; do
  folder=${side%%:*}; flag=${side#*:}
  mkdir -p "$work/ns-$folder"
  printf 'FLAG = %s\n' "$flag" > "$work/ns-$folder/_common.py"
  cat > "$work/ns-$folder/ns_$folder.py" <<PY
import os
import advpr
from _common import FLAG

@advpr.detector("py_ns_$folder", params=[advpr.param("mode", "plain", choices=["plain", "exit", "fork"])])
class Namespaced:
    needs_distances = False
    def __init__(self, mode):
        self.mode = mode
    def detect(self, step):
        if self.mode == "exit":
            os._exit(0)
        if self.mode == "fork" and step.step == 2:
            os.fork()  # parent and child both return
        return FLAG, float(FLAG)
PY
done
ns_run() {  # ns_run OUTPUT [MODE]: both folders' detectors in one run
  "$advpr" run "$src/experiments/default.yaml" trials=2 report=false "cache_dir=$work/cache" "output=$1" \
    ablation.with_paradigm=false "plugin_path=[$work/ns-flags, $work/ns-quiet]" \
    "methods=[{name: flags, detector: {plugin: py_ns_flags, params: {mode: ${2:-plain}}}, navigator: {plugin: probing}},
              {name: quiet, detector: {plugin: py_ns_quiet}, navigator: {plugin: probing}}]"
}
ns_run "$work/ns" > /dev/null 2> "$work/ns.txt" || { tail -5 "$work/ns.txt"; fail "two plugin folders with a _common.py each"; }
python3 - "$work/ns/summary.csv" <<'PY' || fail "a plugin folder imported another folder's _common.py"
import csv, sys
fpr = {r["method"]: float(r["value"]) for r in csv.DictReader(open(sys.argv[1])) if r["metric"] == "detector_fpr"}
assert fpr["flags"] == 1.0 and fpr["quiet"] == 0.0, fpr
PY
printf 'FLAG = False\n' > "$work/ns-flags/_common.py"
ns_run "$work/ns" > /dev/null 2> "$work/ns-again.txt" || fail "the run after editing a helper"
grep -q "re-running $work/ns: its data or plugin files changed" "$work/ns-again.txt" \
  || { cat "$work/ns-again.txt"; fail "editing a helper module did not make the finished run stale"; }
if ns_run "$work/ns-exit" exit > /dev/null 2> "$work/ns-exit.txt"; then fail "os._exit() in a plugin ended advpr with 0"; fi
grep -q "a plugin may not end advpr" "$work/ns-exit.txt" || { tail -5 "$work/ns-exit.txt"; fail "os._exit(): no message"; }
ns_run "$work/ns-fork" fork > /dev/null 2> "$work/ns-fork.txt" || { tail -5 "$work/ns-fork.txt"; fail "a forking plugin"; }
sleep 1
[ -z "$(pgrep -f -- "output=$work/ns-fork" || true)" ] || fail "a process the plugin forked is still running"
[ ! -e "$work/ns-fork/parts" ] || fail "a forking plugin left part files behind"
ns_run "$work/ns-plain" > /dev/null 2>&1
cmp "$work/ns-fork/summary.csv" "$work/ns-plain/summary.csv" || fail "a forking plugin changed the results"

# A detector's score that is no real number is named with its value and type (issue 41, finding 10: "Unable to
# convert call argument to Python object").
mkdir -p "$work/returns"
cat > "$work/returns/returns.py" <<'PY'
import advpr

@advpr.detector("py_returns", params=[advpr.param("kind", "str", choices=["str", "complex", "huge", "flag"])])
class Returns:
    needs_distances = False
    def __init__(self, kind):
        self.score = {"str": "abc", "complex": 1j, "huge": 10**400, "flag": 0.5}[kind]
        self.flag = "yes" if kind == "flag" else True  # Python's truth value took any non-empty str as True
    def detect(self, step):
        return self.flag, self.score

@advpr.navigator("py_returns_state", params=[advpr.param("kind", "float", choices=["float", "bool", "huge"])])
class ReturnsState:
    def __init__(self, kind):
        self.state = {"float": 1.0, "bool": True, "huge": 2**70}[kind]
    def decide(self, obs):
        return self.state

@advpr.defence("py_returns_none", space="image", applies_to_reference=False)
class ReturnsNone:
    def transform_image(self, image, seed):
        return None
PY
# check-plugin runs its checks in child processes of its own: they are advpr's, and the bad score fails them.
if "$advpr" check-plugin "$work/returns/returns.py" > "$work/ret-check.txt" 2>&1; then
  cat "$work/ret-check.txt"; fail "check-plugin passed a detector whose score is a str"
fi
grep -qF "detect() returned the score 'abc' of type str" "$work/ret-check.txt" || { cat "$work/ret-check.txt"; fail "check-plugin: no reason"; }
grep -qF "transform_image() returned None; it returns a uint8 array" "$work/ret-check.txt" \
  || { cat "$work/ret-check.txt"; fail "check-plugin: an image defence returning None"; }
# A flag that is no bool and a state index that is no int are named too (the fresh pass of issue 41: 'yes' was a flag).
for case in "str:the score 'abc' of type str" "complex:the score 1j of type complex" "huge:which is no double" \
            "flag:the flag 'yes' of type str" "state-float:the state index 1.0 of type float" \
            "state-bool:the state index True of type bool" "state-huge:which does not fit an int"; do
  kind=${case%%:*}; text=${case#*:}
  method="{name: r, detector: {plugin: py_returns, params: {kind: $kind}}, navigator: {plugin: probing}}"
  [ "${kind#state-}" != "$kind" ] && method="{name: r, navigator: {plugin: py_returns_state, params: {kind: ${kind#state-}}}}"
  if "$advpr" run "$src/experiments/default.yaml" trials=1 report=false "cache_dir=$work/cache" "output=$work/ret-$kind" \
       ablation.with_paradigm=false "plugin_path=[$work/returns]" "methods=[$method]" \
       > /dev/null 2> "$work/ret.txt"; then fail "a return '$kind' was used"; fi
  grep -qF "$text" "$work/ret.txt" || { tail -2 "$work/ret.txt"; fail "return '$kind': no '$text'"; }
  ! grep -q "Unable to convert\|Unable to cast" "$work/ret.txt" || fail "return '$kind': pybind11's message"
done

# An activated virtualenv (or a pyenv python3) first on PATH does not lend the embedded Python its prefix
# (issue 41, finding 10: plugins then failed with "No module named 'numpy'"); ADVPR_EMBEDDED_PYTHON names another.
python3 -m venv --without-pip "$work/venv"
( . "$work/venv/bin/activate"
  "$advpr" check-plugin "$src/examples/python/isolation_forest_detector.py" > "$work/venv-check.txt" 2>&1 ) \
  || { tail -5 "$work/venv-check.txt"; fail "with a virtualenv active, a plugin that imports NumPy and scikit-learn failed"; }
printf 'import advpr\nimport advpr_no_such_module\n' > "$work/missing_module.py"
if "$advpr" check-plugin "$work/missing_module.py" > "$work/missing.txt" 2>&1; then fail "a missing module loaded"; fi
grep -q "advpr's Python is .* with prefix .*: install the module for it" "$work/missing.txt" \
  || { tail -3 "$work/missing.txt"; fail "a missing module does not say which Python looked for it"; }

# A Python plugin that overflows the C stack (recursion through C past a raised limit) is named, not a bare
# SIGSEGV (issue 41, finding 3): the crash handler runs on an alternate signal stack.
mkdir -p "$work/deep"
cat > "$work/deep/deep.py" <<'PY'
import sys
import advpr

@advpr.detector("py_deep", summary="overflows the C stack")
class Deep:
    needs_distances = False
    def detect(self, step):
        sys.setrecursionlimit(10**8)
        x = []
        for _ in range(10**6):
            x = [x]
        return len(repr(x)) > 0, 0.0
PY
set +e
"$advpr" run "$src/experiments/default.yaml" trials=1 report=false "cache_dir=$work/cache" "output=$work/deep-out" \
  ablation.with_paradigm=false "plugin_path=[$work/deep]" \
  'methods=[{name: deep, detector: {plugin: py_deep}, navigator: {plugin: probing}}]' > /dev/null 2> "$work/deep.txt"
status=$?
set -e
[ "$status" -eq 139 ] || { tail -3 "$work/deep.txt"; fail "a C stack overflow in a plugin: exit $status, not 139"; }
grep -q "fatal signal SIGSEGV inside detector plugin 'py_deep' ($work/deep/deep.py) in detect()" "$work/deep.txt" \
  || { tail -3 "$work/deep.txt"; fail "a C stack overflow in a Python plugin is not named"; }

echo "python plugins: ok"
