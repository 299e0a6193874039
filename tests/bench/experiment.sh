#!/usr/bin/env bash
# ./mint bench experiment [--json FILE] [--script SCRIPT.tcl]... [--scaling N,N,..] [--scaling-s S] [--sweep RUNS]
# Runs the example suite (or the scripts named) on the virtual testbed, in
# virtual-time lockstep, and prints per example: simulated s, wall s, their
# ratio, robots, moves, collisions (robot centres closer than a diameter),
# blocked moves, mean final error of arrived moves (in), and for a replay
# its fidelity (mean / max distance from the intended trajectory, sim m).
# JSON: {"examples": [{"name", "sim_s", "wall_s", "speedup", "robots",
# "moves", "collisions", "blocked", "mean_final_err_in", "fidelity_mean_m",
# "fidelity_max_m", ...}]}
# Then the scaling suite (tests/bench/scaling.tcl): 1, 4 and 12 robots
# (--scaling; "none" skips it) moving at once for 60 simulated s
# (--scaling-s), full vision and pose_source model: wall ms per cycle,
# tracked-vs-true error and detection rate. Then sweep throughput: RUNS seeds (default 4; 0 skips) of
# the diamond through ./mint sweep -j 2, in runs per hour, with full vision and on the virtual twin.
set -euo pipefail
bin=$1; shift
repo=$(cd "$(dirname "$0")/../.." && pwd)
json="" scripts=() scaling="1,4,12" scaling_s=60 sweep_runs=4 sweep_script="$repo/examples/diamond.tcl"
while [ $# -gt 0 ]; do
  case "$1" in
    --json) json=$2; shift 2 ;;
    --script) scripts+=("$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"); shift 2 ;;
    --scaling) scaling=$2; shift 2 ;;
    --scaling-s) scaling_s=$2; shift 2 ;;
    --sweep) sweep_runs=$2; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench experiment: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ "$scaling" = none ] || [[ "$scaling" =~ ^[0-9]+(,[0-9]+)*$ ]] \
  || { echo "bench experiment: --scaling wants robot counts like 1,4,12 (or none), not '$scaling'" >&2; exit 2; }
[[ "$sweep_runs" =~ ^[0-9]+$ ]] || { echo "bench experiment: --sweep wants a number of runs, not '$sweep_runs'" >&2; exit 2; }
if [ ${#scripts[@]} -eq 0 ]; then
  # The suite: every example that runs unattended on the virtual testbed.
  for name in $(cat "$repo/examples/suite.txt"); do scripts+=("$repo/examples/$name"); done
fi
work=$(mktemp -d /tmp/mint-bench-experiment.XXXXXX)
trap 'rm -rf "$work"' EXIT
rows="$work/rows.jsonl"
: > "$rows"
printf '%-22s %8s %8s %8s %6s %6s %6s %7s %9s %9s %9s\n' example sim_s wall_s speedup robots moves coll blocked final_in fid_mean fid_max
for example in "${scripts[@]}"; do
  name=$(basename "$example" .tcl)
  dir="$work/$name"
  mkdir -p "$dir"
  start=$(date +%s.%N)
  (cd "$dir" && MINT_OUT_DIR="$dir" MINT_SCRIPT_DIR="$(dirname "$example")" "$bin/ns" "$example" > ns.log 2>&1) \
    || { tail -20 "$dir/ns.log"; echo "bench experiment: $name failed" >&2; exit 1; }
  end=$(date +%s.%N)
  tclsh8.6 "$repo/tests/bench/experiment-summary.tcl" "$dir/mint.jsonl" "$start" "$end" "$name" "$rows"
done
if [ -n "$json" ]; then
  { echo '{"examples": ['; sed '$!s/$/,/' "$rows"; echo ']}'; } > "$json"
  echo "bench experiment: wrote $json"
fi

# The scaling suite: one run per robot count, the same 6-camera arena.
if [ "$scaling" != none ]; then
echo
echo "scaling suite: robots shuttling in lanes of their own, full vision (sift) and pose_source model, ${scaling_s} simulated s each (load $(cut -d' ' -f1-3 /proc/loadavg))"
printf '%-8s %-7s %9s %9s %10s %9s %12s %12s %9s\n' robots source sim_s wall_s speedup ms/cycle track_err_in err_max_in detected
for source in sift model; do
for n in ${scaling//,/ }; do
  run="$work/scaling-$source-$n"
  mkdir -p "$run"
  start=$(date +%s.%N)
  (cd "$run" && MINT_OUT_DIR="$run" "$bin/ns" "$repo/tests/bench/scaling.tcl" "$n" "$scaling_s" "$source" > ns.log 2>&1) \
    || { tail -20 "$run/ns.log"; echo "bench experiment: the scaling run with $n robots ($source) failed" >&2; exit 1; }
  end=$(date +%s.%N)
  tclsh8.6 "$repo/tests/bench/scaling-row.tcl" "$run/mint.jsonl" "$start" "$end" "$n" 0.05 "$work/scaling-rows" "$source"
done
done
[ -z "$json" ] || tclsh8.6 "$repo/tests/bench/scaling-row.tcl" --merge "$json" "$work/scaling-rows" "$work/scaling-sift-${scaling%%,*}/mint.jsonl"
fi

# Sweep throughput: seeds of the diamond, two at a time.
[ "$sweep_runs" -gt 0 ] || exit 0
# sweep_throughput NAME [--twin]: RUNS seeds of the diamond through ./mint
# sweep -j 2; prints runs per hour and adds {"NAME": {...}} to the JSON.
sweep_throughput() {
  local key=$1; shift
  local label="full vision"
  [ $# -eq 0 ] || label="on the virtual twin (pose_source model)"
  echo
  echo "sweep throughput, $label: $sweep_runs seeds of $(basename "$sweep_script") through ./mint sweep -j 2 $* (load $(cut -d' ' -f1-3 /proc/loadavg))"
  bash "$repo/scripts/sweep.sh" "$sweep_script" --seeds "1-$sweep_runs" -j 2 "$@" --out "$work/$key" > "$work/$key.log" 2>&1 \
    || { tail -20 "$work/$key.log"; echo "bench experiment: the sweep failed" >&2; exit 1; }
  tail -1 "$work/$key.log"
  local per_hour ok source
  per_hour=$(sed -n 's/.*"runs_per_hour":\([0-9.]*\).*/\1/p' "$work/$key/summary.json")
  ok=$(sed -n 's/.*"succeeded":\([0-9]*\).*/\1/p' "$work/$key/summary.json")
  source=$(sed -n 's/.*"pose_source":"\([a-z-]*\)".*/\1/p' "$work/$key/s1/manifest.json")
  printf '%-28s %10s\n' "runs per hour (-j 2)" "$per_hour" "runs exited 0" "$ok/$sweep_runs" "pose source" "$source"
  [ -n "$json" ] || return 0
  tclsh8.6 /dev/stdin "$json" "$key" "$per_hour" "$sweep_runs" "$ok" "$source" <<'TCL'
lassign $argv file key per_hour runs ok source
set f [open $file r]; set doc [string trim [read $f]]; close $f
set doc "[string range $doc 0 end-1],\"$key\":{\"jobs\":2,\"runs\":$runs,\"succeeded\":$ok,\"pose_source\":\"$source\",\"runs_per_hour\":$per_hour}\}"
set f [open $file w]; puts $f $doc; close $f
TCL
}
sweep_throughput sweep
sweep_throughput sweep_twin --twin
