#!/usr/bin/env bash
# Runs the stages that flaked N times and prints how many passed (docs/reliability.md).
#
#   scripts/test-repeat.sh [N]            MODE=clones (default): N fresh clones of HEAD, each at a
#                                         path of another length, each running the whole `make test`
#   MODE=stages scripts/test-repeat.sh N  in this checkout's build-asan: the window tests under
#                                         ASan + UBSan (ctest -R 'View\.'), then the view binary
#                                         (sanitizer options compiled in) with its caches reached
#                                         through paths of 1..8 extra characters; N rounds
#
# The sanitizer crash at exit this guards against depended on the heap layout, which the length
# of the clone's path (and so of every path string the process copies) sets: one clone failed
# 4 runs in 6, the next none. Fresh clones at several path lengths are the real check; the
# stages mode is the quick one (about a minute a round on 2 cores).
# `make test-repeat N=10` runs the clones mode; `make test-repeat N=10 MODE=stages` the other.
set -uo pipefail
cd "$(dirname "$0")/.."
n=${1:-10}
mode=${MODE:-clones}
jobs=${JOBS:-2}
root=${REPEAT_ROOT:-/tmp/blobcast-repeat}
case "$n" in '' | *[!0-9]*) echo "test-repeat: N must be a whole number, not '$n'" >&2; exit 2 ;; esac

passed=0
results=()
case "$mode" in
  clones)
    src=$(pwd)
    rev=$(git rev-parse HEAD)
    mkdir -p "$root"
    shared_link_done=0
    # ccache, where installed, shares the compiles between the clones (paths taken relative to
    # $root, so clones at other paths hit the same entries); the tests still run in each clone.
    if command -v ccache > /dev/null && [ "${REPEAT_CCACHE:-1}" = 1 ]; then
      export CMAKE_CXX_COMPILER_LAUNCHER=ccache CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1
      echo "test-repeat: compiling through ccache (REPEAT_CCACHE=0 to compile each clone from nothing)"
    fi
    for i in $(seq 1 "$n"); do
      # r1-a, r2-aa, r3-aaa, ...: each clone's path one character longer than the last.
      pad=$(printf '%*s' "$i" '' | tr ' ' a)
      dir="$root/r$i-$pad/blobcast"
      rm -rf "$root/r$i-$pad"
      mkdir -p "$root/r$i-$pad"
      # The clone sees ../shared as CI does, when this checkout has one beside it.
      if [ -d "$src/../shared" ]; then ln -s "$(cd "$src/../shared" && pwd)" "$root/r$i-$pad/shared"; shared_link_done=1; fi
      git clone -q "$src" "$dir" && git -C "$dir" checkout -q "$rev"
      log="$root/r$i-$pad.log"
      start=$(date +%s)
      if (cd "$dir" && make test JOBS="$jobs") > "$log" 2>&1; then
        passed=$((passed + 1)); verdict=passed
      else
        verdict="FAILED (log: $log)"
      fi
      secs=$(($(date +%s) - start))
      summary=$(grep -E 'tests passed, [0-9]+ tests failed' "$log" | sed 's/^ *//' | paste -sd ';' -)
      results+=("clone $i ($dir, ${#dir} characters): $verdict in ${secs} s: $summary")
      echo "test-repeat: ${results[-1]}"
      [ "$verdict" = passed ] && rm -rf "$root/r$i-$pad"
    done
    [ "$shared_link_done" = 1 ] || echo "test-repeat: no ../shared beside this checkout: the clones skip the shared-frame tests"
    ;;
  stages)
    build=${BUILD_ASAN:-build-asan}
    [ -x "$build/bin/blobcast" ] || { echo "test-repeat: no $build/bin/blobcast: run make asan-build first" >&2; exit 2; }
    b=$(cd "$build" && pwd)
    # The sanitizer options are compiled into the binaries (tests/sanitizer/sanitizer_defaults.cpp).
    links=$(mktemp -d)
    trap 'rm -rf "$links"' EXIT
    for i in $(seq 1 "$n"); do
      ok=1
      (cd "$build" && ctest -R '^View\.' -j "$jobs" --output-on-failure) > "$links/view_$i.log" 2>&1 || ok=0
      for k in 1 2 3 4 5 6 7 8; do
        pad=$(printf '%*s' "$((i * 8 + k))" '' | tr ' ' c)
        ln -sfn "$b" "$links/$pad"
        if ! env "BLOBCAST_DEVICE=Portable Computing Language" BLOBCAST_CACHE_DIR="$links/$pad/kernel-cache" \
          POCL_CACHE_DIR="$links/$pad/pocl-cache" \
          xvfb-run -a -s '-screen 0 640x480x24' "$b/bin/blobcast" view data/default.json --exit-after 6 --width 64 \
          --height 48 --events 'frame 1 key M; frame 2 key T; frame 3 key minus' > "$links/direct.log" 2>&1; then
          ok=0
          cp "$links/direct.log" "/tmp/blobcast-test-repeat-direct-$i-$k.log"
          echo "test-repeat: round $i: view run $k failed: $(grep -m1 -E 'Tracer|ERROR|error' "$links/direct.log") (log: /tmp/blobcast-test-repeat-direct-$i-$k.log)"
        fi
      done
      summary=$(grep -E 'tests passed' "$links/view_$i.log" | sed 's/^ *//')
      if [ "$ok" = 1 ]; then passed=$((passed + 1)); verdict=passed; else verdict=FAILED; cp "$links/view_$i.log" "/tmp/blobcast-test-repeat-view-$i.log"; fi
      results+=("round $i: $verdict: ctest View.*: $summary; 8 direct view runs")
      echo "test-repeat: ${results[-1]}"
    done
    ;;
  *) echo "test-repeat: MODE must be clones or stages, not '$mode'" >&2; exit 2 ;;
esac
echo "test-repeat: $(date -u +%Y-%m-%d), $(nproc) cores, mode $mode: $passed of $n passed"
echo "repeat: $passed passed, $((n - passed)) failed"
[ "$passed" -eq "$n" ]
