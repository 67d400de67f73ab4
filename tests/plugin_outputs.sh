#!/usr/bin/env bash
# The kernel checks what attack plugins return where it enters the loop
# (issue 28): NaN in an attacked vector (it used to run on, or read
# reference_position[-1] under ASan), a location outside the vector, an image
# attack that changes the image's size. Each run fails naming the attack, its
# plugin and library, the query and the descriptor, and writes no results.
set -euo pipefail
advpr=$1; src=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
faulty=$(cd "$(dirname "$advpr")/../lib/test-fixtures-faulty-attacks" && pwd)
"$advpr" generate-route "$work/route" frames=60 >/dev/null
export ADVPR_ROUTE="$work/route"
common=(trials=2 report=false "cache_dir=$work/cache" "plugin_path=[$faulty]")
check() {  # NAME PLUGIN PATTERN [ARGS...]
  local name=$1 plugin=$2 pattern=$3; shift 3
  if "$advpr" run "$src/experiments/default.yaml" "${common[@]}" "attacks.list=[{plugin: $plugin}]" "$@" \
       "output=$work/$name" >/dev/null 2>"$work/err"; then
    echo "FAIL: $name: the run succeeded"; exit 1
  fi
  for p in "attack '$plugin' (plugin $plugin, $faulty/libfaulty_attacks.so)" "$pattern" "descriptor '"; do
    grep -qF -- "$p" "$work/err" || { echo "FAIL: $name: stderr lacks '$p'"; cat "$work/err"; exit 1; }
  done
  [ ! -e "$work/$name/trials.csv" ] || { echo "FAIL: $name wrote trials.csv"; exit 1; }
  echo "ok: $name"
}
check nan nan_attack "wrote nan at dimension 0"
check out_of_range out_of_range_attack "outside the vector's 0.."
check resize resizing_attack "an image attack must keep the image's size and type" attacks.space=image \
  "descriptors=[{plugin: thumbnail, name: thumb, params: {width: 16, height: 12, patch: 0}}]" \
  "methods=[{name: baseline, navigator: {plugin: fixed}}]"
