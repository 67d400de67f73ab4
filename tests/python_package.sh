#!/usr/bin/env bash
# The Python package installs the Python way, offline (issue 42, finding 6):
# `pip install --no-build-isolation ./python` into a fresh venv (Debian's
# numpy/pandas/setuptools/wheel through --system-site-packages, --no-index:
# nothing downloaded), and a wheel from `pip wheel` into a second one. Each
# installed package, imported from elsewhere, has the project's version, its
# type stubs (py.typed, _advpr.pyi naming exactly the compiled module's
# public names), runs a manifest and renders in Jupyter.
# Usage: python_package.sh SRC BUILD_DIR
set -euo pipefail
src=$(cd "$1" && pwd); build=$(cd "$2" && pwd)
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
py=/usr/bin/python3
if ! $py -c "import setuptools, wheel, pip, venv" 2>/dev/null; then
  echo "SKIP: Debian's python3-pip, python3-setuptools, python3-wheel and python3-venv are needed"; exit 77
fi
version=$(sed -nE 's/^project\(advpr VERSION ([0-9.]+).*/\1/p' "$src/CMakeLists.txt")
"$build/bin/advpr" generate-route "$work/route" frames=40 >/dev/null
cp -r "$src/python" "$work/python-src"  # pip builds in the tree: keep the checkout free of its build/ and egg-info
export ADVPR_BUILD_DIR="$build" ADVPR_SOURCE_DIR="$src" PIP_NO_INDEX=1 PIP_DISABLE_PIP_VERSION_CHECK=1
check() {  # check VENV: the installed package, imported from elsewhere
  (cd "$work" && ADVPR_ROUTE="$work/route" "$1/bin/python" - "$version" "$src" "$work/out-$(basename "$1")" <<'PY') \
    || fail "the package installed in $1"
import ast, importlib.util, os, sys
import advpr
from advpr import _advpr
version, src, out = sys.argv[1:4]
assert advpr.__version__ == version == _advpr.version, (advpr.__version__, version, _advpr.version)
where = os.path.dirname(advpr.__file__)
assert "site-packages" in where and not where.startswith(src), where
for typed in ("py.typed", "_advpr.pyi"):
    assert os.path.exists(os.path.join(where, typed)), typed
stub = ast.parse(open(os.path.join(where, "_advpr.pyi")).read())
declared = set()
for node in stub.body:
    if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and not (
            isinstance(node, ast.ClassDef) and any(getattr(b, "id", "") == "TypedDict" for b in node.bases)):
        declared.add(node.name)
    elif isinstance(node, ast.AnnAssign):
        declared.add(node.target.id)
public = {n for n in dir(_advpr) if not n.startswith("_")}
assert declared == public, (sorted(declared - public), sorted(public - declared))
assert advpr.run.__annotations__["return"] == "Results"
results = advpr.run(os.path.join(src, "experiments", "default.yaml"), trials=2, report=False, output=out, progress=False)
assert len(results.summary) > 0 and "advpr.Results" in results._repr_html_()
PY
}
$py -m venv --system-site-packages "$work/venv"
"$work/venv/bin/pip" install -q --no-build-isolation "$work/python-src" > "$work/pip.log" 2>&1 || { cat "$work/pip.log"; fail "pip install"; }
check "$work/venv"
"$work/venv/bin/pip" wheel -q --no-build-isolation --no-deps -w "$work/dist" "$work/python-src" > "$work/wheel.log" 2>&1 \
  || { cat "$work/wheel.log"; fail "pip wheel"; }
wheel=$(ls "$work"/dist/advpr-"$version"-cp3*-linux_*.whl) || fail "no platform wheel in $work/dist: $(ls "$work/dist")"
$py -m venv --system-site-packages "$work/venv2"
"$work/venv2/bin/pip" install -q "$wheel" > "$work/pip2.log" 2>&1 || { cat "$work/pip2.log"; fail "pip install of the wheel"; }
check "$work/venv2"
# A Python user's first hour as docs/python.md writes it: the installed package runs a manifest with
# the detector the guide shows (its code taken from the guide), which passes check-plugin and
# goes into the results database beside the built-in ones.
mkdir -p "$work/first-hour/plugins-in-python"
$py - "$src/docs/python.md" "$work/first-hour/plugins-in-python/threshold.py" <<'PY'
import re, sys
guide = open(sys.argv[1]).read()
section = guide[guide.index("## Writing a Python plugin"):]
code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
assert "@advpr.detector(\"py_threshold\"" in code, code
open(sys.argv[2], "w").write(code)
PY
"$build/bin/advpr" check-plugin "$work/first-hour/plugins-in-python/threshold.py" > "$work/check.txt" 2>&1 \
  || { cat "$work/check.txt"; fail "check-plugin of the guide's detector"; }
cat > "$work/first-hour/mine.yaml" <<YAML
name: mine
base: [$src/experiments/default.yaml]
trials: 3
ablation: {with_paradigm: false}
plugin_path: [plugins-in-python]
methods:
  - {name: baseline, navigator: {plugin: fixed, params: {state: fast}}}
  - {name: threshold, detector: {plugin: py_threshold, params: {threshold: 0.3}}, navigator: {plugin: probing}}
YAML
(cd "$work/first-hour" && ADVPR_ROUTE="$work/route" "$work/venv2/bin/python" - <<'PY') || fail "the first hour in Python"
import advpr
r = advpr.run("mine.yaml", output="results/mine", progress=False)
w = advpr.wide(r.summary)
assert list(w["method"].cat.categories) == ["baseline", "threshold"], w["method"]
assert (w[w.method == "threshold"]["detector_tpr"].notna()).all()
PY
"$build/bin/advpr" db add "$work/first-hour/results/mine" --db "$work/first-hour/results.sqlite" > /dev/null 2>&1 \
  || fail "db add of the Python user's run"
"$build/bin/advpr" db query summary method=threshold metric=mean_error --db "$work/first-hour/results.sqlite" \
  | grep -q "threshold" || fail "the Python detector is not in the database"
"$build/bin/advpr" db report "$work/first-hour/comparison.html" --db "$work/first-hour/results.sqlite" > /dev/null \
  && grep -q ">threshold<" "$work/first-hour/comparison.html" || fail "the comparison page has no Python detector"
echo "python package: pip install and a wheel, offline, and the first hour: ok ($(basename "$wheel"))"
