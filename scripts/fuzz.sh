#!/usr/bin/env bash
# `make fuzz`: fuzzes every parser with libFuzzer for a while (docs/reliability.md).
#   FUZZ_SECONDS=120   seconds per target        FUZZ_TARGETS="scene mesh_obj"   a subset
#   BUILD_FUZZ=build-fuzz                        BUILD=build (where the test suite wrote its files)
# Each target's corpus grows in $BUILD_FUZZ/fuzz/corpus/<target>/, seeded from the committed
# tests/fuzz/corpus/<target>/, tests/fuzz/regressions/<target>/, data/*.json (scenes) and the
# files the test suite wrote under $BUILD/test-output/ (run `make test` first for those).
# A crash, a finding (see tests/fuzz/fuzz_targets.h) or an allocation above the malloc limit
# stops that target and leaves the input in $BUILD_FUZZ/fuzz/artifacts/<target>/; the script
# then exits 1. Turn each such input into a regression test: copy it to
# tests/fuzz/regressions/<target>/, fix the parser, and `make test` replays it from then on.
set -euo pipefail
cd "$(dirname "$0")/.."

BUILD_FUZZ=${BUILD_FUZZ:-build-fuzz}
BUILD=${BUILD:-build}
SECONDS_PER_TARGET=${FUZZ_SECONDS:-120}
TARGETS=${FUZZ_TARGETS:-"scene particles_vtk particles_bgeo particles_ply particles_xyz particles_csv particles_vtu particles_npy mesh_obj mesh_ply"}
MALLOC_LIMIT_MB=${FUZZ_MALLOC_LIMIT_MB:-512}

if [ ! -f "$BUILD_FUZZ/CMakeCache.txt" ]; then
  cmake -S . -B "$BUILD_FUZZ" -DBLOBCAST_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ >/dev/null
fi
cmake --build "$BUILD_FUZZ" -j "${JOBS:-2}"

extensions() {
  case "$1" in
    scene) echo json ;;
    particles_vtk) echo vtk ;;
    particles_bgeo) echo "bgeo gz" ;;
    particles_ply | mesh_ply) echo ply ;;
    particles_xyz) echo xyz ;;
    particles_csv) echo csv ;;
    particles_vtu) echo "vtu vtp" ;;
    particles_npy) echo npy ;;
    mesh_obj) echo obj ;;
  esac
}

work="$BUILD_FUZZ/fuzz"
summary=()
failed=0
for t in $TARGETS; do
  seeds="$work/seeds/$t"
  rm -rf "$seeds"
  mkdir -p "$seeds" "$work/corpus/$t" "$work/artifacts/$t"
  [ "$t" = scene ] && cp data/*.json "$seeds/"
  for ext in $(extensions "$t"); do
    for dir in "$BUILD/test-output" build-asan/test-output; do
      [ -d "$dir" ] || continue
      # the test suite's inputs, small ones only; names made unique by their path
      find "$dir" -type f -iname "*.$ext" -size -256k -print0 |
        while IFS= read -r -d '' f; do cp "$f" "$seeds/$(echo "$f" | tr '/' '_')"; done
    done
  done
  dirs=("$work/corpus/$t" "tests/fuzz/corpus/$t" "$seeds")
  [ -d "tests/fuzz/regressions/$t" ] && dirs+=("tests/fuzz/regressions/$t")
  echo "fuzz: $t for ${SECONDS_PER_TARGET} s ($(find "${dirs[@]}" -type f | wc -l) inputs to start from)"
  log="$work/$t.log"
  start=$(date +%s)
  if "$BUILD_FUZZ/bin/fuzz_$t" -max_total_time="$SECONDS_PER_TARGET" -malloc_limit_mb="$MALLOC_LIMIT_MB" -timeout=10 \
      -print_final_stats=1 -artifact_prefix="$work/artifacts/$t/" "${dirs[@]}" >"$log" 2>&1; then
    status=ok
  else
    status="FAILED: see $log and $work/artifacts/$t/"
    failed=1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
  summary+=("$(printf '%-16s %10s executions in %4d s, %s, corpus %d files: %s' "$t" "${runs:-?}" \
    $(($(date +%s) - start)) "${cov:-cov: ?}" "$(find "$work/corpus/$t" -type f | wc -l)" "$status")")
done
printf '%s\n' "fuzz summary:" "${summary[@]}"
exit $failed
