#!/usr/bin/env bash
# ./mint check: the diamond on its testbed's virtual twin (pose_source:
# model) and on the hardware template's (not calibrated: the kinematic
# model, saying why) passes (exit 0) with its pauses, duration, fidelity and
# caveat printed; an experiment with an impossible move exits 1 naming it.
set -u
repo=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/mint-check-test.XXXXXX)
trap 'rm -rf "$work"' EXIT
export MINT_NO_SETUP=1 MINT_OUT_ROOT=$work
fail() { echo "FAIL: $*"; exit 1; }
# The diamond's own virtual testbed: the twin runs pose_source: model.
out=$("$repo/mint" check "$repo/examples/diamond.tcl" 2>&1); rc=$?
echo "$out"
[ $rc -eq 0 ] || fail "diamond on its testbed's twin: exit $rc"
grep -q "check: nothing would fail" <<<"$out" || fail "no verdict"
grep -q "^duration: 90.0 s of simulated time" <<<"$out" || fail "no duration"
grep -q '"pose_source":"model"' "$work/check-diamond/mint.jsonl" || fail "the twin is not pose_source model"
grep -q '"source":"model"' "$work/check-diamond/mint.jsonl" || fail "the twin's poses are not the error model's"
! grep -q '"source":"ground-truth"' "$work/check-diamond/mint.jsonl" || fail "a kinematic pose on the model twin"
grep -q '"reason":"arrived".*"type":"outcome"' "$work/check-diamond/mint.jsonl" || fail "no arrival on the twin"
grep -q "^fidelity: pose_source model: the real drivers" <<<"$out" || fail "the output does not say which fidelity"
grep -q "^not promised: real timing.*error model was measured on virtual cameras" <<<"$out" || fail "the caveat does not name the model's limits"
# The hardware template before calibration: its cameras' views are unknown,
# so the twin says it falls back to the kinematic model, and why.
out=$("$repo/mint" check "$repo/examples/diamond.tcl" "$repo/examples/testbed-hardware.yaml" 2>&1); rc=$?
echo "$out"
[ $rc -eq 0 ] || fail "diamond on the hardware twin: exit $rc"
grep -q "check: nothing would fail" <<<"$out" || fail "no verdict"
grep -q "^duration: 90.0 s of simulated time" <<<"$out" || fail "no duration"
grep -q "^not promised: " <<<"$out" || fail "no caveat"
grep -q '"pose_source":"ground-truth"' "$work/check-diamond/mint.jsonl" || fail "the uncalibrated hardware twin is not the kinematic model"
grep -q "^fidelity: pose_source ground-truth: .*camera cam0's calibration file .* cannot be read" <<<"$out" \
  || fail "the fallback to the kinematic model is not explained"
grep -q '"reason":"arrived".*"type":"outcome"' "$work/check-diamond/mint.jsonl" || fail "no arrival on the twin"
out=$("$repo/mint" check "$repo/tests/tcl/check_fails.tcl" 2>&1); rc=$?
echo "$out"
[ $rc -eq 1 ] || fail "an impossible move: exit $rc, not 1"
grep -q "is inside obstacle 0" <<<"$out" || fail "the failing move is not named"
grep -q "check: something would fail" <<<"$out" || fail "no verdict"
echo "mint_check: ok"
