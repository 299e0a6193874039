#!/usr/bin/env bash
# The distributed set-up of examples/testbed-distributed.yaml end to end, on
# this machine: two mint-camera-server processes (cam0-2, cam3-5), a
# mint-noded per robot (virtual Roombas, lockstep), a mint-agent using them,
# and ns (RemoteAgent) driving it; every daemon on an ipc:// endpoint in a
# fresh directory (the example's tcp://127.0.0.1:PORT becomes
# ipc://DIR/PORT.sock). distributed.tcl checks the moves; then every daemon
# must exit 0 on SIGTERM.
#   distributed.sh BIN_DIR     (ns, mint-agent, mint-camera-server, mint-noded)
set -eu
bin=$1 here=$(cd "$(dirname "$0")" && pwd)
example="$here/../../examples/testbed-distributed.yaml"
work=$(mktemp -d /tmp/mint-distributed-test.XXXXXX)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; for f in "$work"/*.log; do echo "== $f"; cat "$f"; done; exit 1; }

sed "s|tcp://127\.0\.0\.1:\([0-9]*\)|ipc://$work/\1.sock|g" "$example" > "$work/testbed-distributed.yaml"
grep -q "tcp://" "$work/testbed-distributed.yaml" && fail "an endpoint of the example was not substituted"
cp "$here/distributed.tcl" "$here/testlib.tcl" "$work/"
testbed="$work/testbed-distributed.yaml"

# name, socket, command...: started in the background, its pid in pids, its
# stdout and stderr in NAME.log.
names=()
start() {
  local name=$1; shift
  "$@" > "$work/$name.log" 2>&1 &
  pids+=($!) names+=("$name")
}
wait_for_socket() {
  for _ in $(seq 150); do [ -S "$1" ] && return 0; sleep 0.1; done
  fail "no socket $1"
}
# The example's robot starts, for the nodeds' --start.
start_of() { sed -n "s/.*id: $1,.* start: \[\([^]]*\)\].*/\1/p" "$testbed" | tr -d ' '; }

start camera-server-a "$bin/mint-camera-server" --testbed "$testbed" --cameras cam0,cam1,cam2 --server-id camera-server-a
start camera-server-b "$bin/mint-camera-server" --testbed "$testbed" --cameras cam3,cam4,cam5 --server-id camera-server-b
start noded-r0 "$bin/mint-noded" --robot virtual --protocol sci --start "$(start_of r0)" --bind "ipc://$work/5580.sock"
start noded-r1 "$bin/mint-noded" --robot virtual --protocol oi --start "$(start_of r1)" --bind "ipc://$work/5581.sock"
for s in 5560 5561 5580 5581; do wait_for_socket "$work/$s.sock"; done
start agent "$bin/mint-agent" --testbed "$testbed" --bind "ipc://$work/5570.sock"
wait_for_socket "$work/5570.sock"

cd "$work"
MINT_OUT_DIR="$work" "$bin/ns" "$work/distributed.tcl" > ns.log 2>&1 || fail "ns through the distributed set-up"
grep "distributed: ok" ns.log

# SIGTERM to each daemon: it must stop cleanly (exit 0). The agent first: the
# others must not notice a missing client.
for i in 4 0 1 2 3; do
  kill -TERM "${pids[$i]}"
  rc=0; wait "${pids[$i]}" || rc=$?
  [ $rc -eq 0 ] || fail "${names[$i]} exited $rc on SIGTERM"
  grep -q "stopped" "$work/${names[$i]}.log" || fail "${names[$i]} did not say it stopped"
done
pids=()
echo "distributed: all daemons stopped cleanly"
