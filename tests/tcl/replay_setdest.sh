#!/usr/bin/env bash
# replay_setdest.sh NS SETDEST NODES ROBOTS DURATION: writes a scenario with
# ns-2's own setdest (default 1150 x 950 field) and replays it
# (replay_setdest.tcl) on ROBOTS robots of the kinematic twin.
set -eu
ns=$1 setdest=$2 nodes=$3 robots=$4 duration=$5
here=$(cd "$(dirname "$0")" && pwd)
scen=$(mktemp /tmp/mint-setdest.XXXXXX)  # setdest also writes .rand_state beside it
testbed=$(mktemp /tmp/mint-testbed.XXXXXX.yaml)
trap 'rm -f "$scen" "$testbed"' EXIT
# The replay testbed with ROBOTS robots (spare ones would stand in the way).
awk -v n="$robots" '/^  - \{id: r/ {if (++k > n) next} {print}' "$here/testbed-replay.yaml" > "$testbed"
(cd "$(dirname "$scen")" && "$setdest" -v 1 -n "$nodes" -p 2 -M 20 -t "$duration" -x 1150 -y 950) > "$scen"  # it writes .rand_state where it runs
MINT_SCENARIO=$scen MINT_TESTBED=$testbed MINT_ROBOTS=$robots MINT_DURATION=$duration "$here/run-ns-test.sh" "$ns" "$here/replay_setdest.tcl" \
  || { echo "FAIL with this scenario:"; cat "$scen"; exit 1; }
