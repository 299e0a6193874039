#!/usr/bin/env bash
# One run of a sweep (a line of jobs.txt, see scripts/sweep.sh):
#   sweep-run.sh [--twin] SWEEP_DIR RUN SEED SCRIPT [NAME=VALUE ...] -- [SCRIPT ARGS ...]
# Runs the experiment in SWEEP_DIR/RUN/ with MINT_SEED=SEED and
# MINT_PARAM_NAME=VALUE (--twin: on its testbed's virtual twin, MINT_CHECK=1
# as under ./mint check), then writes its manifest.json (commit, file hashes,
# seed, parameters, pose source) and status (exit code and wall seconds).
set -uo pipefail
twin=0
[ "${1:-}" != --twin ] || { twin=1; shift; }
sweep=$1 run=$2 seed=$3 script=$4; shift 4
repo=$(cd "$(dirname "$0")/.." && pwd)
params=()
while [ $# -gt 0 ] && [ "$1" != -- ]; do params+=("$1"); shift; done
[ $# -gt 0 ] && shift
dir="$sweep/$run"
rm -rf "$dir"
mkdir -p "$dir"
env_args=(MINT_OUT_DIR="$dir" MINT_SCRIPT_DIR="$(dirname "$script")" MINT_SEED="$seed" MINT_CHECK="$twin")
for kv in ${params[@]+"${params[@]}"}; do env_args+=("MINT_PARAM_$kv"); done
t0=$(date +%s.%N)
(cd "$dir" && env "${env_args[@]}" "$repo/build/bin/ns" "$script" "$@" > ns.log 2>&1)
rc=$?
t1=$(date +%s.%N)
[ ! -f "$dir/mint.jsonl" ] || "$repo/build/bin/mint-plot" "$dir/mint.jsonl" "$dir/trajectories.png" > /dev/null 2>&1 || true
tclsh8.6 "$repo/scripts/sweep-manifest.tcl" "$dir" "$repo" "$script" "$seed" "$rc" "$t0" "$t1" \
  ${params[@]+"${params[@]}"} -- "$@"
done_runs=$(find "$sweep" -mindepth 2 -maxdepth 2 -name manifest.json | wc -l)
total=$(wc -l < "$sweep/jobs.txt" 2>/dev/null || echo "?")
printf 'mint sweep: %s/%s done: %s exit %d in %.1f s\n' "$done_runs" "$total" "$run" "$rc" "$(tclsh8.6 <<< "puts [expr {$t1 - $t0}]")"
exit $rc
