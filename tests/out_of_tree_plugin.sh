#!/usr/bin/env bash
# Installs advpr into a temporary prefix, builds templates/plugin against the
# installed package (no access to the source tree's targets), and runs the new
# plugin from a manifest with the installed advpr.
set -euo pipefail
build=$1; src=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cp -r "$src/templates/plugin" "$work/plugin"
cmake -S "$work/plugin" -B "$work/plugin/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/plugin/build" >/dev/null
test -f "$work/plugin/build/libadvpr_attack_gaussian.so"
test -f "$work/plugin/build/libadvpr_detector_route_prior.so"
test -f "$work/plugin/build/libadvpr_detector_percentile.so"
export ADVPR_PLUGIN_PATH="$work/plugin/build"
listing=$("$work/prefix/bin/advpr" plugins)
grep -q "gaussian" <<<"$listing"
grep -q "route_prior" <<<"$listing"
# The installed advpr runs the conformance suite on the third party's libraries.
for lib in libadvpr_attack_gaussian.so libadvpr_detector_route_prior.so libadvpr_detector_percentile.so; do
  "$work/prefix/bin/advpr" check-plugin "$work/plugin/build/$lib" >"$work/check" || { cat "$work/check"; exit 1; }
  grep -q ": conforms" "$work/check"
done
if "$work/prefix/bin/advpr" check-plugin "$build/lib/test-fixtures/libbroken_attack.so" >"$work/check"; then
  echo "check-plugin passed a broken attack"; exit 1
fi
grep -q "overreaching: FAILS" "$work/check"
grep -q "$work/prefix/lib/advpr/plugins/libadvpr_attack_flat.so" <<<"$listing"
"$work/prefix/bin/advpr" generate-route "$work/route" frames=100 >/dev/null
cd "$work/plugin"
ADVPR_ROUTE="$work/route" "$work/prefix/bin/advpr" run manifest.yaml "cache_dir=$work/cache" 2>"$work/log" >"$work/out"
grep -q "Table II layout" "$work/out"
grep -q "route_prior" results/gaussian-template/summary.csv
test -s results/gaussian-template/record.json
# A plugin that calls into the kernel (not the plugin API, advpr::api) does not link.
mkdir -p "$work/kernel_call"
cat >"$work/kernel_call/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.18)
project(kernel_call CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(advpr REQUIRED)
advpr_add_plugin(detector_kernel_call kernel_call.cpp)
CMAKE
cat >"$work/kernel_call/kernel_call.cpp" <<'CPP'
#include <vector>
// The kernel's headers are not installed (include/advpr/ is the plugin API), so a plugin that
// wants a kernel function declares it: metrics::mean lives in libadvpr_core, not libadvpr_api.
namespace advpr::metrics { double mean(const std::vector<double>& values); }
extern "C" __attribute__((visibility("default"))) double advpr_kernel_call() {
  return advpr::metrics::mean({1.0, 2.0});
}
CPP
# Nor can it include one: the installed headers are the plugin API alone.
test ! -e "$work/prefix/include/advpr/manifest.hpp" || { echo "a kernel header (manifest.hpp) is installed"; exit 1; }
test -e "$work/prefix/include/advpr/detector.hpp" || { echo "the plugin API (detector.hpp) is not installed"; exit 1; }
cmake -S "$work/kernel_call" -B "$work/kernel_call/build" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
if cmake --build "$work/kernel_call/build" >"$work/kernel_call.log" 2>&1; then
  echo "a plugin calling into the kernel linked"; exit 1
fi
grep -q "undefined reference to .advpr::metrics::mean" "$work/kernel_call.log" || { cat "$work/kernel_call.log"; exit 1; }
# The installed Python package (built with pybind11) finds the installed kernel's plugins, and the
# installed advpr reads a plugin written in Python.
if [ -d "$work/prefix/lib/advpr/python/advpr" ]; then
  PYTHONPATH="$work/prefix/lib/advpr/python" /usr/bin/python3 -c "
import advpr, sys
p = advpr.plugins()
assert any(l.startswith(sys.argv[1]) for l in p.library), list(p.library)[:3]" "$work/prefix/lib/advpr/plugins" \
    || { echo "the installed Python package does not find the installed plugins"; exit 1; }
  "$work/prefix/bin/advpr" check-plugin "$src/examples/python/match_ratio_detector.py" > "$work/check_py"
  grep -q "py_match_ratio: conforms" "$work/check_py" || { cat "$work/check_py"; echo "the installed advpr does not read a Python plugin"; exit 1; }
fi
echo "out-of-tree plugin: ok"
