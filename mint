#!/usr/bin/env bash
# mint — MiNT mobility: ns-2 experiments that move (virtual or real) Roombas.
#
#   ./mint run [-q] SCRIPT.tcl [args]
#                                  run an experiment; output in out/<script>/
#                                  (--view: watch it live in the browser)
#   ./mint view out/NAME           replay a finished run in the browser
#   ./mint check SCRIPT.tcl [testbed.yaml]
#                                  try it on the testbed's virtual twin first;
#                                  exit 1 when a move would fail
#   ./mint render out/NAME         the run as a video (out/NAME/run.avi)
#   ./mint test                    the whole test suite (ctest)
#   ./mint bench NAME [--json F]   benchmarks: tracking, navigation, roomba, experiment,
#                                  fuzz (--seconds N, --runs R per harness), soak (--minutes M,
#                                  --pose-source model)
#   ./mint sweep SCRIPT.tcl --seeds A-B [--set NAME=V1,V2] [-j N]
#                                  replicas of an experiment (out/<script>/sweep/),
#                                  summary table, plot, GNU parallel / Slurm job lists
#   ./mint stop TESTBED.yaml       software stop: every noded of the file, and its running experiments
#   ./mint camera-server|agent|noded|roomba-sim|calibrate|radiod|air [--help]
#   ./mint setup                   only install, fetch and build
#
# Every command first sets itself up (idempotently): Debian packages, the
# ns-2.35 source package, patches, and the build in build/.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
build="$repo/build"
bin="$build/bin"
out_root=${MINT_OUT_ROOT:-$repo/out}  # where out/<script>/ directories go

say() { echo "mint: $*" >&2; }

setup() {
  # The test suite runs ./mint commands inside the build it is testing.
  [ -z "${MINT_NO_SETUP:-}" ] || return 0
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

usage() { sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; }

# The pids of our ns and mint-agent processes whose arguments name FILE
# (./mint run makes file arguments absolute).
processes_on() {
  local file=$1 pid exe arg
  for pid in /proc/[0-9]*; do
    pid=${pid#/proc/}
    exe=$(readlink "/proc/$pid/exe" 2>/dev/null) || continue
    case "$(basename "$exe")" in ns|mint-agent) ;; *) continue ;; esac
    while IFS= read -r -d '' arg; do
      if [ "$arg" = "$file" ]; then echo "$pid"; break; fi
    done < "/proc/$pid/cmdline" 2>/dev/null || true
  done
}

# ./mint stop: no set-up first when the tool is built (an emergency stop
# must not wait for a build).
stop() {
  [ $# -ge 1 ] && [ -f "$1" ] || { say "usage: ./mint stop TESTBED.yaml [--timeout-ms MS]"; exit 2; }
  local file
  file=$(cd "$(dirname "$1")" && pwd)/$(basename "$1"); shift
  [ -x "$bin/mint-stop" ] || setup
  local pid status=0
  # Running experiments and agents on this file: SIGTERM makes them stop
  # every robot they drive in process (then flush their output).
  for pid in $(processes_on "$file"); do
    say "stopping $(basename "$(readlink "/proc/$pid/exe")") (pid $pid) running $file"
    kill -TERM "$pid" 2>/dev/null || true
  done
  "$bin/mint-stop" "$file" "$@" || status=$?
  say "a software stop: a lab also needs a hardware one (see README, Safety)"
  exit "$status"
}

cmd=${1:-}
[ -n "$cmd" ] || { usage; exit 2; }
shift

case "$cmd" in
  -h|--help|help) usage ;;
  setup) setup ;;
  stop) stop "$@" ;;
  run)
    [ "${1:-}" = "-q" ] && { export MINT_QUIET=1; shift; }  # no progress line
    [ $# -ge 1 ] || { say "usage: ./mint run [-q] SCRIPT.tcl [args, e.g. a testbed file]"; exit 2; }
    script=$1; shift
    [ -f "$script" ] || { say "no such script: $script"; exit 2; }
    setup
    script_abs=$(cd "$(dirname "$script")" && pwd)/$(basename "$script")
    name=$(basename "$script" .tcl)
    out="$out_root/$name"
    mkdir -p "$out"
    rm -f "$out"/mint.jsonl "$out"/trajectories.png "$out"/view.url
    say "running $script (output in out/$name/)"
    t0=$SECONDS
    # ns runs in the output directory: a script's relative output files land
    # there, and arguments naming files (a testbed file) are made absolute.
    # --view and its --view-* options are ours, not the script's.
    args=() view_env=() view=0
    view_bind=127.0.0.1 view_port=8470 view_token= view_pace=realtime
    while [ $# -gt 0 ]; do
      case "$1" in
        --view) view=1 ;;
        --view-bind|--view-port|--view-token|--view-pace)
          [ $# -ge 2 ] || { say "$1 needs a value"; exit 2; }
          view=1
          case "$1" in
            --view-bind) view_bind=$2 ;;
            --view-port) view_port=$2 ;;
            --view-token) view_token=$2 ;;
            --view-pace) view_pace=$2 ;;
          esac
          shift ;;
        *) if [ -e "$1" ]; then args+=("$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"); else args+=("$1"); fi ;;
      esac
      shift
    done
    if [ $view = 1 ]; then
      view_env=(MINT_VIEW="$view_bind:$view_port" MINT_VIEW_TOKEN="$view_token" MINT_VIEW_PACE="$view_pace")
      say "--view: open the URL printed below; a virtual run goes at $view_pace pace (1x, fast or pause on the page)"
    fi
    (cd "$out" && env ${view_env[@]+"${view_env[@]}"} MINT_BIN_DIR="$bin" MINT_OUT_DIR="$out" MINT_SCRIPT_DIR="$(dirname "$script_abs")" "$bin/ns" "$script_abs" ${args[@]+"${args[@]}"})
    if [ -f "$out/mint.jsonl" ]; then
      "$bin/mint-plot" "$out/mint.jsonl" "$out/trajectories.png"
    fi
    tclsh8.6 "$repo/scripts/manifest.tcl" "$out" "$repo" "$script_abs" ${args[@]+"${args[@]}"}
    say "done in $((SECONDS - t0)) s: $(cd "$out" && ls | tr '\n' ' ')"
    ;;
  view)
    [ $# -ge 1 ] || { say "usage: ./mint view out/NAME [--bind ADDR] [--port N] [--token TEXT]"; exit 2; }
    setup
    exec "$bin/mint-view" "$@"
    ;;
  render)
    [ $# -ge 1 ] && [ -f "$1/mint.jsonl" ] || { say "usage: ./mint render out/NAME [--fps N] [--speed X] (a run's output directory)"; exit 2; }
    dir=$1; shift
    setup
    exec "$bin/mint-render" "$dir/mint.jsonl" "$dir/run.avi" "$@"
    ;;
  check)
    [ $# -ge 1 ] || { say "usage: ./mint check SCRIPT.tcl [testbed.yaml]"; exit 2; }
    script=$1; shift
    [ -f "$script" ] || { say "no such script: $script"; exit 2; }
    setup
    script_abs=$(cd "$(dirname "$script")" && pwd)/$(basename "$script")
    out="$out_root/check-$(basename "$script" .tcl)"
    mkdir -p "$out"
    rm -f "$out"/mint.jsonl
    args=()
    for a in "$@"; do
      if [ -e "$a" ]; then args+=("$(cd "$(dirname "$a")" && pwd)/$(basename "$a")"); else args+=("$a"); fi
    done
    say "checking $script on its testbed's virtual twin (output in out/$(basename "$out")/)"
    rc=0
    (cd "$out" && MINT_CHECK=1 MINT_OUT_DIR="$out" MINT_SCRIPT_DIR="$(dirname "$script_abs")" \
      "$bin/ns" "$script_abs" ${args[@]+"${args[@]}"} > "$out/ns.log" 2>&1) || rc=$?
    exec tclsh8.6 "$repo/scripts/check-report.tcl" "$out/mint.jsonl" "$rc" "$out/ns.log"
    ;;
  test)
    setup
    ctest --test-dir "$build" --output-on-failure -j"$(nproc 2>/dev/null || echo 2)" "$@"
    ;;
  sweep)
    case "${1:-}" in -h|--help|"") exec bash "$repo/scripts/sweep.sh" --help ;; esac
    setup
    exec bash "$repo/scripts/sweep.sh" "$@"
    ;;
  bench)
    [ $# -ge 1 ] || { say "usage: ./mint bench tracking|navigation|roomba|experiment|fuzz|soak [--json FILE]"; exit 2; }
    name=$1; shift
    setup
    if [ "$name" = experiment ]; then exec bash "$repo/tests/bench/experiment.sh" "$bin" "$@"; fi
    if [ "$name" = view ]; then exec /usr/bin/python3 "$repo/view/bench/view_cost.py" "$bin" "$@"; fi
    if [ "$name" = fuzz ]; then exec /usr/bin/python3 "$repo/tests/fuzz/bench.py" "$@"; fi
    [ -x "$bin/mint-bench-$name" ] || { say "unknown benchmark '$name' (have: $(cd "$bin" && ls mint-bench-* 2>/dev/null | sed 's/mint-bench-//' | tr '\n' ' '))"; exit 2; }
    exec "$bin/mint-bench-$name" "$@"
    ;;
  camera-server|agent|noded|roomba-sim|calibrate|plot|radiod|air)
    setup
    [ -x "$bin/mint-$cmd" ] || { say "mint-$cmd is not built"; exit 1; }
    exec "$bin/mint-$cmd" "$@"
    ;;
  *) say "unknown command '$cmd'"; usage; exit 2 ;;
esac
