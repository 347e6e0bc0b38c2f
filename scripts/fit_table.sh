#!/usr/bin/env bash
# Regenerates the fit results table of docs/fitting.md: every target at 100, 300 and 1000
# nodes, radii only and radii+centres (--fit-centres), one markdown row per fit, from the
# reports `blobcast fit --report` writes. Usage:
#   scripts/fit_table.sh [BLOBCAST] [OUT_DIR] [NODE COUNTS...]
# Defaults: build/bin/blobcast, /tmp/fit_table, 100 300 1000. Needs jq. Slow (the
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
mkdir -p "$out"
echo "| target | nodes | fitted | RMS % | p99 % target→fit | Hausdorff % | components fit / target | solve s | total s |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for target in "${targets[@]}"; do
  name=$(basename "${target#procedural:}" .obj)
  if [[ $target != procedural:* && ! -f $target ]]; then
    echo "fit_table: $target is missing, skipped" >&2
    continue
  fi
  for n in "${counts[@]}"; do
    for mode in radii radii+centres; do
      extra=()
      [ "$mode" = radii+centres ] && extra=(--fit-centres)
      report="$out/${name}_${n}_${mode}.report.json"
      "$blobcast" fit "$target" --nodes "$n" -o "$out/${name}_${n}_${mode}.json" --report "$report" --quiet \
          "${extra[@]}" > "$out/${name}_${n}_${mode}.log" 2>&1
      jq -r --arg t "$name" --arg m "$mode" \
        '"| \($t) | \(.nodes) | \($m) | \(.error.rms_percent_of_diagonal*1000|round/1000) | \(.error.target_to_fit.p99_percent*1000|round/1000) | \(.error.hausdorff_percent_of_diagonal*100|round/100) | \(.error.fit_components) / \(.error.target_components) | \(.seconds.solve*10|round/10) | \(.seconds.total*10|round/10) |"' \
        "$report"
    done
  done
done
