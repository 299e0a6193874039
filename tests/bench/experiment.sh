#!/usr/bin/env bash
# ./mint bench experiment [--json FILE] [--script SCRIPT.tcl]
# How fast a whole experiment runs on the virtual testbed: the diamond
# example (or SCRIPT) in virtual-time lockstep, simulated seconds per wall
# second, tracked poses per wall second, and how its moves ended.
set -euo pipefail
bin=$1; shift
repo=$(cd "$(dirname "$0")/../.." && pwd)
json="" script="$repo/examples/diamond.tcl"
while [ $# -gt 0 ]; do
  case "$1" in
    --json) json=$2; shift 2 ;;
    --script) script=$(cd "$(dirname "$2")" && pwd)/$(basename "$2"); shift 2 ;;
    -h|--help) sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench experiment: unknown argument $1" >&2; exit 2 ;;
  esac
done
work=$(mktemp -d /tmp/mint-bench-experiment.XXXXXX)
trap 'rm -rf "$work"' EXIT
start=$(date +%s.%N)
(cd "$work" && MINT_OUT_DIR="$work" MINT_SCRIPT_DIR="$(dirname "$script")" "$bin/ns" "$script" > ns.log 2>&1) \
  || { tail -20 "$work/ns.log"; echo "bench experiment: the experiment failed" >&2; exit 1; }
end=$(date +%s.%N)
tclsh8.6 "$repo/tests/bench/experiment-summary.tcl" "$work/mint.jsonl" "$start" "$end" "$(basename "$script")" "$json"
