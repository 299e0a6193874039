#!/usr/bin/env bash
# mint-plot on a damaged mint.jsonl: a line that is not JSON, or a record
# without the fields its type carries, is skipped with its file and line and
# the picture still drawn; a picture name with no image format is an error
# naming it (exit 1), not an abort; so is a header the picture cannot be drawn from.
set -euo pipefail
plot=$1
work=$(mktemp -d /tmp/mint-plot-test.XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cat > "$work/run.jsonl" <<'LOG'
{"arena":{"height_in":120.0,"width_in":144.0},"cameras":[{"footprint_in":[[54,0],[54,72],[0,72],[0,0]],"id":"cam0","source":"virtual"}],"cycle_ms":50.0,"file":"testbed.yaml","obstacles":[],"pose_source":"sift","robots":[{"id":"r0","radius_in":6.7,"start":[10.0,10.0,0.0]}],"scale":{"origin_sim_m":[0.0,0.0],"sim_m_per_arena_in":8.0},"seed":1,"t":0.0,"type":"testbed"}
{"type":"pose","robot":"r0","t":0.5,"x_in":12,"y_in":10}
not json at all
{"type":"pose","t":1,"x_in":3}
{"type":"request","robot":"r0","t":1}
{"type":"pose","robot":"r0","t":1.5,"x_in":20,"y_in":14}
LOG
rc=0
"$plot" "$work/run.jsonl" "$work/paths.png" > "$work/log" 2>&1 || rc=$?
[ $rc -eq 0 ] || { cat "$work/log"; fail "mint-plot exited $rc on skippable records"; }
[ -s "$work/paths.png" ] || fail "no picture written"
for line in 3 4 5; do
  grep -q "run.jsonl:$line: .*skipped" "$work/log" || { cat "$work/log"; fail "line $line not reported as skipped"; }
done
rc=0
"$plot" "$work/run.jsonl" "$work/paths.xyz" > "$work/log2" 2>&1 || rc=$?
[ $rc -eq 1 ] || { cat "$work/log2"; fail "an unknown picture format: exit $rc, not 1"; }
grep -q "cannot write $work/paths.xyz" "$work/log2" || { cat "$work/log2"; fail "the picture's name is not given"; }
# A header without the arena's size: an error naming the log, not an abort.
sed '1s/"arena":{[^}]*},//' "$work/run.jsonl" > "$work/noarena.jsonl"
rc=0
"$plot" "$work/noarena.jsonl" "$work/paths.png" > "$work/log3" 2>&1 || rc=$?
[ $rc -eq 1 ] || { cat "$work/log3"; fail "a header without the arena: exit $rc, not 1"; }
grep -q "noarena.jsonl: its testbed header line lacks" "$work/log3" || { cat "$work/log3"; fail "the damaged header is not named"; }
echo "plot_bad_records: ok"
