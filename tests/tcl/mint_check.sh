#!/usr/bin/env bash
# ./mint check: the diamond on the virtual twin of the hardware template
# passes (exit 0) with its pauses, duration and caveat printed; an
# experiment with an impossible move exits 1 naming it.
set -u
repo=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/mint-check-test.XXXXXX)
trap 'rm -rf "$work"' EXIT
export MINT_NO_SETUP=1 MINT_OUT_ROOT=$work
fail() { echo "FAIL: $*"; exit 1; }
out=$("$repo/mint" check "$repo/examples/diamond.tcl" "$repo/examples/testbed-hardware.yaml" 2>&1); rc=$?
echo "$out"
[ $rc -eq 0 ] || fail "diamond on the hardware twin: exit $rc"
grep -q "check: nothing would fail" <<<"$out" || fail "no verdict"
grep -q "^duration: 90.0 s of simulated time" <<<"$out" || fail "no duration"
grep -q "^not promised: " <<<"$out" || fail "no caveat"
grep -q '"pose_source":"ground-truth"' "$work/check-diamond/mint.jsonl" || fail "the twin is not the kinematic model"
grep -q '"reason":"arrived".*"type":"outcome"' "$work/check-diamond/mint.jsonl" || fail "no arrival on the twin"
out=$("$repo/mint" check "$repo/tests/tcl/check_fails.tcl" 2>&1); rc=$?
echo "$out"
[ $rc -eq 1 ] || fail "an impossible move: exit $rc, not 1"
grep -q "is inside obstacle 0" <<<"$out" || fail "the failing move is not named"
grep -q "check: something would fail" <<<"$out" || fail "no verdict"
echo "mint_check: ok"
