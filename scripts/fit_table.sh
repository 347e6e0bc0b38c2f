#!/usr/bin/env bash
# Regenerates the fit results table of docs/fitting.md: every target at 100, 300 and 1000
# nodes, radii only and radii+centres (--fit-centres), one markdown row per fit, from the
# reports `blobcast fit --report` writes. Usage:
#   scripts/fit_table.sh [BLOBCAST] [OUT_DIR] [NODE COUNTS...]
# Defaults: build/bin/blobcast, /tmp/fit_table, 100 300 1000. FIT_TABLE_MODES picks the
# modes (default "radii radii+centres"), FIT_TABLE_TARGETS the targets (default: bunny,
# Spot and the five procedural ones; names as blobcast fit takes them). A fit that fails
# gives a row with its error message. Needs jq and /usr/bin/time (CPU seconds: user +
# sys, less affected by a loaded machine than the wall-clock seconds). Slow (the
# radii+centres fits at 1000 nodes take minutes each).
set -euo pipefail
blobcast=${1:-build/bin/blobcast}
out=${2:-/tmp/fit_table}
shift $(( $# > 2 ? 2 : $# )) || true
counts=("$@")
[ ${#counts[@]} -eq 0 ] && counts=(100 300 1000)
here=$(cd "$(dirname "$0")/.." && pwd)
targets=("$here/../shared/data/meshes/stanford-bunny.obj" "$here/../shared/data/meshes/spot.obj"
         procedural:table procedural:chair procedural:torus procedural:dumbbell procedural:quadruped)
[ -n "${FIT_TABLE_TARGETS:-}" ] && read -r -a targets <<< "$FIT_TABLE_TARGETS"
mkdir -p "$out"
read -r -a modes <<< "${FIT_TABLE_MODES:-radii radii+centres}"
echo "| target | nodes | fitted | RMS % | p99 % target→fit | max % target→fit | Hausdorff % | components fit / target | solve s | total s | CPU s |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for target in "${targets[@]}"; do
  name=$(basename "${target#procedural:}" .obj)
  if [[ $target != procedural:* && ! -f $target ]]; then
    echo "fit_table: $target is missing, skipped" >&2
    continue
  fi
  for n in "${counts[@]}"; do
    for mode in "${modes[@]}"; do
      extra=()
      [ "$mode" = radii+centres ] && extra=(--fit-centres)
      report="$out/${name}_${n}_${mode}.report.json"
      log="$out/${name}_${n}_${mode}.log"
      if ! /usr/bin/time -f "%U %S" -o "$out/${name}_${n}_${mode}.time" "$blobcast" fit "$target" --nodes "$n" \
           -o "$out/${name}_${n}_${mode}.json" --report "$report" --quiet "${extra[@]}" > "$log" 2>&1; then
        echo "| $name | $n | $mode | failed: $(grep -m1 'error:' "$log" | sed 's/|/\\|/g') |"
        continue
      fi
      cpu=$(awk '{printf "%.1f", $1 + $2}' "$out/${name}_${n}_${mode}.time")
      jq -r --arg t "$name" --arg m "$mode" --arg cpu "$cpu" \
        '"| \($t) | \(.nodes) | \($m) | \(.error.rms_percent_of_diagonal*1000|round/1000) | \(.error.target_to_fit.p99_percent*1000|round/1000) | \(.error.target_to_fit.max_percent*100|round/100) | \(.error.hausdorff_percent_of_diagonal*100|round/100) | \(.error.fit_components) / \(.error.target_components) | \(.seconds.solve*10|round/10) | \(.seconds.total*10|round/10) | \($cpu) |"' \
        "$report"
    done
  done
done
