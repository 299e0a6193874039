#!/usr/bin/env bash
# mint — MiNT mobility: ns-2 experiments that move (virtual or real) Roombas.
#
#   ./mint run SCRIPT.tcl [args]   run an experiment; output in out/<script>/
#   ./mint test                    the whole test suite (ctest)
#   ./mint bench NAME [--json F]   benchmarks: tracking, navigation, roomba, experiment
#   ./mint camera-server|agent|noded|roomba-sim|calibrate [--help]
#   ./mint setup                   only install, fetch and build
#
# Every command first sets itself up (idempotently): Debian packages, the
# ns-2.35 source package, patches, and the build in build/.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
build="$repo/build"
bin="$build/bin"

say() { echo "mint: $*" >&2; }

setup() {
  local t0=$SECONDS
  bash "$repo/scripts/setup-deps.sh"
  bash "$repo/scripts/fetch-ns2.sh" "$build/ns2-source"
  bash "$repo/scripts/prepare-ns2.sh" "$build/ns2-source" "$build/ns-2.35"
  if [ ! -f "$build/CMakeCache.txt" ]; then
    cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo ${MINT_CMAKE_ARGS:-} > "$build/cmake-configure.log" 2>&1 \
      || { cat "$build/cmake-configure.log" >&2; say "cmake configure failed"; exit 1; }
  fi
  cmake --build "$build" -j"$(nproc 2>/dev/null || echo 2)" > "$build/cmake-build.log" 2>&1 \
    || { grep -E 'error|Error' "$build/cmake-build.log" | head -30 >&2; tail -30 "$build/cmake-build.log" >&2
         say "build failed (full log: $build/cmake-build.log)"; exit 1; }
  [ $((SECONDS - t0)) -lt 5 ] || say "set-up and build took $((SECONDS - t0)) s"
}

usage() { sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; }

cmd=${1:-}
[ -n "$cmd" ] || { usage; exit 2; }
shift

case "$cmd" in
  -h|--help|help) usage ;;
  setup) setup ;;
  run)
    [ $# -ge 1 ] || { say "usage: ./mint run SCRIPT.tcl [args, e.g. a testbed file]"; exit 2; }
    script=$1; shift
    [ -f "$script" ] || { say "no such script: $script"; exit 2; }
    setup
    script_abs=$(cd "$(dirname "$script")" && pwd)/$(basename "$script")
    name=$(basename "$script" .tcl)
    out="$repo/out/$name"
    mkdir -p "$out"
    rm -f "$out"/mint.jsonl "$out"/trajectories.png
    say "running $script (output in out/$name/)"
    t0=$SECONDS
    # ns runs in the output directory: a script's relative output files land
    # there, and arguments naming files (a testbed file) are made absolute.
    args=()
    for a in "$@"; do
      if [ -e "$a" ]; then args+=("$(cd "$(dirname "$a")" && pwd)/$(basename "$a")"); else args+=("$a"); fi
    done
    (cd "$out" && MINT_OUT_DIR="$out" MINT_SCRIPT_DIR="$(dirname "$script_abs")" "$bin/ns" "$script_abs" ${args[@]+"${args[@]}"})
    if [ -f "$out/mint.jsonl" ]; then
      "$bin/mint-plot" "$out/mint.jsonl" "$out/trajectories.png"
    fi
    say "done in $((SECONDS - t0)) s: $(cd "$out" && ls | tr '\n' ' ')"
    ;;
  test)
    setup
    ctest --test-dir "$build" --output-on-failure -j"$(nproc 2>/dev/null || echo 2)" "$@"
    ;;
  bench)
    [ $# -ge 1 ] || { say "usage: ./mint bench tracking|navigation|roomba|experiment [--json FILE]"; exit 2; }
    name=$1; shift
    setup
    if [ "$name" = experiment ]; then exec bash "$repo/tests/bench/experiment.sh" "$bin" "$@"; fi
    [ -x "$bin/mint-bench-$name" ] || { say "unknown benchmark '$name' (have: $(cd "$bin" && ls mint-bench-* 2>/dev/null | sed 's/mint-bench-//' | tr '\n' ' '))"; exit 2; }
    exec "$bin/mint-bench-$name" "$@"
    ;;
  camera-server|agent|noded|roomba-sim|calibrate|plot)
    setup
    [ -x "$bin/mint-$cmd" ] || { say "mint-$cmd is not built"; exit 1; }
    exec "$bin/mint-$cmd" "$@"
    ;;
  *) say "unknown command '$cmd'"; usage; exit 2 ;;
esac
