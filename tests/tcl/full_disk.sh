#!/usr/bin/env bash
# A write that fails ends the run non-zero naming the file (issue 11.8):
# ns runs full_disk.tcl with MINT_OUT_DIR (and its working directory, where
# the script opens trace.tr) on a 1 MiB tmpfs until it fills; the run
# ends within a few seconds of it, non-zero, naming the file. Needs mount
# (root); skipped (77) where it is refused.
#   full_disk.sh NS FILL     FILL: trace (ns's trace.tr) | jsonl (mint.jsonl)
#                            | removed (no tmpfs: the out directory removed mid-run)
set -u
ns=$(cd "$(dirname "$1")" && pwd)/$(basename "$1") fill=$2 here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d /tmp/mint-full-disk.XXXXXX)
out="$work/out"
mkdir "$out"
cleanup() { cd /; umount "$out" 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT
if [ "$fill" = removed ]; then
  # The out directory removed mid-run: writes into removed files succeed
  # and are lost, so the run must notice and end naming the file.
  cd "$out"
  MINT_FILL=none MINT_OUT_DIR="$out" MINT_SCRIPT_DIR="$here" MINT_QUIET=1 timeout 300 "$ns" "$here/full_disk.tcl" \
    > "$work/ns.log" 2>&1 &
  pid=$!
  # Mid-move: once r0's move is logged.
  for _ in $(seq 600); do grep -q '"type":"request"' "$out/mint.jsonl" 2>/dev/null && break; sleep 0.1; done
  cd / && rm -rf "$out"
  rc=0; wait $pid || rc=$?
  [ $rc -ne 0 ] && [ $rc -ne 124 ] || { cat "$work/ns.log"; echo "FAIL (removed): ns exited $rc"; exit 1; }
  grep -Eq "cannot write $out/(trace\.tr|trace\.nam|mint\.jsonl): .*removed" "$work/ns.log" ||
    { cat "$work/ns.log"; echo "FAIL (removed): no message naming the removed file"; exit 1; }
  echo "full_disk (removed): ns exited $rc: $(grep -m1 'cannot write' "$work/ns.log")"
  exit 0
fi
if ! mount -t tmpfs -o size=1m mint-full-disk "$out" 2> "$work/mount.err"; then
  echo "SKIP: cannot mount a 1 MiB tmpfs ($(cat "$work/mount.err")): needs root"
  exit 77
fi
cd "$out"
# trace: only the trace files on the small disk (mint.jsonl beside it), so
# the failure is ns's C++ trace writes, found by the run's output checks.
out_dir=$out
[ "$fill" = trace ] && out_dir=$work
rc=0
MINT_FILL=$fill MINT_OUT_DIR="$out_dir" MINT_SCRIPT_DIR="$here" MINT_QUIET=1 timeout 300 "$ns" "$here/full_disk.tcl" \
  > "$work/ns.log" 2>&1 || rc=$?
fail() { echo "FAIL ($fill): $*"; tail -20 "$work/ns.log"; df -h "$out"; ls -la "$out"; exit 1; }
[ $rc -ne 0 ] || fail "ns exited 0 on a full disk"
[ $rc -ne 124 ] || fail "ns did not end on a full disk (timeout)"
case $fill in
  trace) file="$out/trace\.(tr|nam)" ;;
  jsonl) file="$out/mint\.jsonl" ;;
esac
grep -Eq "cannot write $file: No space left on device" "$work/ns.log" || fail "no message naming the file"
grep -q "Aborted\|terminate called" "$work/ns.log" && fail "ns aborted"
echo "full_disk ($fill): ns exited $rc: $(grep -Em1 "cannot write $file" "$work/ns.log")"
if [ "$fill" = jsonl ]; then
  # The pictures on the full disk: an error naming them, not a truncated file.
  bin=$(dirname "$ns")
  head -n 200 "$out/mint.jsonl" > "$work/log.jsonl"
  for tool in "mint-plot:trajectories.png" "mint-render:run.avi"; do
    rc=0
    "$bin/${tool%%:*}" "$work/log.jsonl" "$out/${tool#*:}" > "$work/${tool%%:*}.log" 2>&1 || rc=$?
    [ $rc -ne 0 ] || { cat "$work/${tool%%:*}.log"; echo "FAIL: ${tool%%:*} exited 0 on a full disk"; exit 1; }
    grep -q "cannot write $out/${tool#*:}" "$work/${tool%%:*}.log" ||
      { cat "$work/${tool%%:*}.log"; echo "FAIL: ${tool%%:*} did not name ${tool#*:}"; exit 1; }
    echo "full_disk (${tool%%:*}): $(grep -m1 'cannot write' "$work/${tool%%:*}.log")"
  done
fi
