#!/usr/bin/env bash
# ./mint render's tool: a short replay's mint.jsonl becomes an MJPEG AVI with
# one frame per speed/fps simulated seconds; a broken log is refused with
# its line.
set -eu
ns=$1 bin=$2
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d /tmp/mint-render-test.XXXXXX)
trap 'rm -rf "$work"' EXIT
cd "$work"
MINT_OUT_DIR="$work" MINT_SCRIPT_DIR="$here" MINT_BM_FILE=replay-bm.movements "$ns" "$here/replay_bonnmotion.tcl" > ns.log 2>&1 \
  || { cat ns.log; echo "FAIL: the replay did not run"; exit 1; }
out=$("$bin/mint-render" mint.jsonl run.avi --fps 10 --speed 5)
echo "$out"
[ "$(head -c 4 run.avi)" = RIFF ] && [ "$(dd if=run.avi bs=1 skip=8 count=4 2>/dev/null)" = "AVI " ] \
  || { echo "FAIL: run.avi is not an AVI file"; exit 1; }
# The run ends at 60 s: 60 / (5 / 10) + 1 frames.
grep -q ": 121 frames, 60.0 s of simulation" <<<"$out" || { echo "FAIL: unexpected frame count"; exit 1; }
[ "$(stat -c %s run.avi)" -gt 100000 ] || { echo "FAIL: run.avi is too small to hold 121 frames"; exit 1; }
printf '{"type":"testbed"\n' > bad.jsonl
if "$bin/mint-render" bad.jsonl bad.avi 2> err.txt; then echo "FAIL: a broken log was accepted"; exit 1; fi
grep -q "bad.jsonl:1: not JSON" err.txt || { cat err.txt; echo "FAIL: the error does not name the line"; exit 1; }
echo "render: ok"
