#!/usr/bin/env bash
# End to end through a separate mint-agent process: ns (RemoteAgent) <->
# ZeroMQ/protobuf <-> mint-agent. The same move_arrives.tcl checks apply.
set -eu
bin=$1 here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d /tmp/mint-remote-test.XXXXXX)
trap 'kill $agent 2>/dev/null || true; rm -rf "$work"' EXIT
endpoint="ipc://$work/agent.sock"
sed "s|^seed: 7|seed: 7\nagent: $endpoint|" "$here/testbed-test.yaml" > "$work/testbed-test.yaml"
grep -q "^agent: $endpoint" "$work/testbed-test.yaml"
cp "$here/move_arrives.tcl" "$here/testlib.tcl" "$work/"
"$bin/mint-agent" --testbed "$work/testbed-test.yaml" --bind "$endpoint" > "$work/agent.log" 2>&1 &
agent=$!
for _ in $(seq 100); do [ -S "$work/agent.sock" ] && break; sleep 0.1; done
cd "$work"
if ! MINT_OUT_DIR="$work" "$bin/ns" "$work/move_arrives.tcl" > ns.log 2>&1; then
  cat ns.log agent.log; echo "FAIL: ns through mint-agent"; exit 1
fi
grep "move_arrives: ok" ns.log
kill -TERM $agent; wait $agent || { echo "FAIL: mint-agent did not exit cleanly"; cat agent.log; exit 1; }
echo "remote_agent: ok"
