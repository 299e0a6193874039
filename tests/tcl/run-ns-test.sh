#!/usr/bin/env bash
# Runs one Tcl end-to-end test with our ns in a scratch directory.
#   run-ns-test.sh NS SCRIPT                  -> passes if ns exits 0
#   run-ns-test.sh NS SCRIPT --fails PATTERN  -> passes if ns exits non-zero
#                                                and prints PATTERN (grep -E)
#   run-ns-test.sh NS SCRIPT --check CHECK.tcl -> ns must exit 0, then tclsh
#                                                runs CHECK.tcl on the outputs
set -u
ns=$1 script=$2
work=$(mktemp -d /tmp/mint-tcl-test.XXXXXX)
trap 'rm -rf "$work"' EXIT
cd "$work"
MINT_OUT_DIR="$work" MINT_SCRIPT_DIR="$(dirname "$script")" "$ns" "$script" > out.log 2>&1
rc=$?
if [ "${3:-}" = "--fails" ]; then
  if [ $rc -eq 0 ]; then cat out.log; echo "FAIL: ns exited 0"; exit 1; fi
  grep -E -q -- "$4" out.log || { cat out.log; echo "FAIL: output lacks: $4"; exit 1; }
  grep -E -- "$4" out.log
  exit 0
fi
cat out.log
[ $rc -eq 0 ] || exit $rc
if [ "${3:-}" = "--check" ]; then
  tclsh8.6 "$4" || exit 1
fi
exit 0
