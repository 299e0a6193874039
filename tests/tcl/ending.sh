#!/usr/bin/env bash
# Ending an experiment stops the robots (issue 11.5), for real: ns runs
# ending.tcl (robot r0 mid-move), and the run is ended by SIGTERM, SIGINT,
# two signals, the script's exit, an uncaught error, or its mint-agent dying.
# Each time mint.jsonl must show the stop sent to r0 (an "operator stop"
# naming the cause, r0's move ended by it), r0 standing afterwards (its
# last poses after the stop all at one place), and trace.tr, trace.nam and
# mint.jsonl each ending on a complete line.
#   ending.sh BIN_DIR CASE     CASE: term-rt int-rt term-virtual twice-rt exit-rt error-virtual agent-dies
set -u
bin=$(cd "$1" && pwd) case=$2 here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d /tmp/mint-ending-test.XXXXXX)
ns_pid="" agent_pid=""
trap '[ -n "$ns_pid" ] && kill -KILL "$ns_pid" 2>/dev/null; [ -n "$agent_pid" ] && kill -KILL "$agent_pid" 2>/dev/null; rm -rf "$work"' EXIT
fail() { echo "FAIL ($case): $*"; for f in "$work"/*.log; do echo "== $f"; cat "$f"; done; exit 1; }
cp "$here/ending.tcl" "$here/testlib.tcl" "$here/testbed-test.yaml" "$work/"
cd "$work"

time_mode=virtual-time ending=signal
case $case in
  term-rt|int-rt|twice-rt|exit-rt) time_mode=real-time ;;
esac
case $case in
  exit-rt) ending=exit ;;
  error-virtual) ending=error ;;
esac
if [ "$case" = agent-dies ]; then
  endpoint="ipc://$work/agent.sock"
  sed -i "s|^seed: 7|seed: 7\nagent: $endpoint|" testbed-test.yaml
  "$bin/mint-agent" --testbed "$work/testbed-test.yaml" --bind "$endpoint" > agent.log 2>&1 &
  agent_pid=$!
  for _ in $(seq 100); do [ -S "$work/agent.sock" ] && break; sleep 0.1; done
  [ -S "$work/agent.sock" ] || fail "mint-agent did not start"
fi

MINT_ENDING=$ending MINT_ENDING_TIME=$time_mode MINT_OUT_DIR="$work" MINT_QUIET=1 \
  "$bin/ns" "$work/ending.tcl" > ns.log 2>&1 &
ns_pid=$!
# Mid-move: once the script said so (the move started at 0.5 s).
for _ in $(seq 600); do grep -q '^moving' ns.log && break; kill -0 $ns_pid 2>/dev/null || break; sleep 0.1; done
signalled=$(date +%s.%N)
case $case in
  term-rt|term-virtual) kill -TERM $ns_pid ;;
  int-rt) kill -INT $ns_pid ;;
  twice-rt)
    # Two signals sent together may arrive as one: the second once the
    # first is being handled (the run is stopping the robots).
    kill -TERM $ns_pid
    for _ in $(seq 500); do grep -q 'stopping every robot' ns.log && break; sleep 0.01; done
    kill -TERM $ns_pid
    signalled=$(date +%s.%N) ;;
  agent-dies) grep -q '^moving' ns.log || fail "never mid-move"; kill -KILL $agent_pid; agent_pid="" ;;
esac
# A run that does not end within 60 s fails the test.
for _ in $(seq 600); do kill -0 $ns_pid 2>/dev/null || break; sleep 0.1; done
ended=$(date +%s.%N)
kill -KILL $ns_pid 2>/dev/null
rc=0; wait $ns_pid || rc=$?
ns_pid=""
took=$(echo "$ended - $signalled" | bc)
echo "$case: ns exited $rc, $took s after the cause"

expect_rc=0 reason=""
case $case in
  term-rt|term-virtual) expect_rc=143 reason=SIGTERM ;;
  int-rt) expect_rc=130 reason=SIGINT ;;
  twice-rt) expect_rc=143 ;;
  exit-rt) expect_rc=0 reason=exit ;;
  error-virtual) expect_rc=1 reason=error ;;
  agent-dies) expect_rc=1 reason="" ;;
esac
[ "$rc" -eq "$expect_rc" ] || fail "ns exited $rc, expected $expect_rc"
grep -q '^moving' ns.log || fail "the run never got mid-move"

# Every output ends on a complete line.
for f in trace.tr trace.nam mint.jsonl; do
  [ -s "$f" ] || fail "$f is empty or missing"
  [ "$(tail -c 1 "$f" | od -An -c | tr -d ' ')" = '\n' ] || fail "$f does not end on a complete line"
done

if [ "$case" = twice-rt ]; then
  # The second signal exits at once (no cycles waited for).
  [ "$(echo "$took < 1.0" | bc)" = 1 ] || fail "a second signal took $took s to end the run"
  grep -q "SIGTERM again" ns.log || fail "no message for the second signal"
  echo "ending ($case): ok"
  exit 0
fi
if [ "$case" = agent-dies ]; then
  grep -Eq "mint: .*(mint-agent|$work/agent.sock).*" ns.log || fail "no message naming the mint-agent"
  grep -q "Aborted\|terminate called" ns.log && fail "ns aborted"
  grep -q '"type":"end"' mint.jsonl || fail "no end record"
  echo "ending ($case): ok ($(grep -m1 'mint: ' ns.log))"
  exit 0
fi

# The stop, its cause, r0's move ended by it, r0 standing afterwards.
tclsh8.6 "$here/check_ending.tcl" "$reason" || fail "mint.jsonl: see above"
echo "ending ($case): ok"
