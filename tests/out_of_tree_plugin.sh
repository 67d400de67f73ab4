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
ADVPR_ROUTE="$work/route" "$work/prefix/bin/advpr" run manifest.yaml "cache_dir=$work/cache" 2>"$work/log" >/dev/null
grep -q "Table II layout" "$work/log"
grep -q "route_prior" results/gaussian-template/summary.csv
test -s results/gaussian-template/record.json
echo "out-of-tree plugin: ok"
