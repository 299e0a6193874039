#!/usr/bin/env bash
# ./mint sweep end to end: a 2-seed x 2-speed sweep of sweep_probe.tcl, run
# once by ./mint sweep -j 2 and once from its job list through GNU parallel;
# every run's manifest carries its seed (and the testbed used it), the
# summary has the four rows with the script's mint-report figures, the same
# seed gives the same mint.jsonl, another seed does not.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/mint-sweep-test.XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
probe="$repo/tests/tcl/sweep_probe.tcl"

bash "$repo/scripts/sweep.sh" "$probe" --seeds 3-4 --set speed=40,60 -j 2 --out "$work/a" > "$work/a.log" 2>&1 \
  || { cat "$work/a.log"; fail "./mint sweep failed"; }
for f in summary.csv summary.json plot.svg jobs.txt slurm.sh; do [ -s "$work/a/$f" ] || fail "no $f"; done
[ "$(wc -l < "$work/a/summary.csv")" -eq 5 ] || { cat "$work/a/summary.csv"; fail "summary.csv: not a header and 4 runs"; }
head -1 "$work/a/summary.csv" | grep -q 'speed,arrival_s' || fail "summary.csv lacks the parameter and report columns"
for run in s3-speed_40 s3-speed_60 s4-speed_40 s4-speed_60; do
  m="$work/a/$run/manifest.json"
  [ -f "$m" ] || fail "no manifest for $run"
  seed=${run#s}; seed=${seed%%-*}
  grep -q "\"seed\":$seed,\"testbed_seed\":$seed," "$m" || { cat "$m"; fail "$run: the testbed did not use seed $seed"; }
  grep -q '"exit":0' "$m" || { tail "$work/a/$run/ns.log"; fail "$run did not exit 0"; }
  grep -q '"type":"report"' "$work/a/$run/mint.jsonl" || fail "$run: no report records"
done
grep -q '"speed":"60"' "$work/a/summary.json" || fail "summary.json lacks the parameters"
grep -q '"reports":{"arrival_s":' "$work/a/summary.json" || fail "summary.json lacks the reports"
grep -q '<circle' "$work/a/plot.svg" || fail "plot.svg has no points"
# Slower runs arrive later.
arr() { sed -n 's/.*"name":"arrival_s","t":[0-9.]*,"type":"report","value":\([0-9.]*\).*/\1/p;T;q' "$1"; }
a40=$(arr "$work/a/s3-speed_40/mint.jsonl") a60=$(arr "$work/a/s3-speed_60/mint.jsonl")
[ -n "$a40" ] && [ -n "$a60" ] || fail "no arrival_s reports ($a40, $a60)"
awk -v a="$a40" -v b="$a60" 'BEGIN { exit !(a > b) }' || fail "speed 40 arrived at $a40 s, not after speed 60 ($a60 s)"

# The job list through GNU parallel, as another machine would run it.
bash "$repo/scripts/sweep.sh" "$probe" --seeds 3-4 --set speed=40,60 --jobs-only --out "$work/b" > /dev/null 2>&1
[ "$(wc -l < "$work/b/jobs.txt")" -eq 4 ] || fail "jobs.txt: not 4 lines"
grep -q '#SBATCH --array=1-4' "$work/b/slurm.sh" || fail "slurm.sh is not a 4-task array"
parallel -j 2 --joblog "$work/b/joblog.tsv" < "$work/b/jobs.txt" > /dev/null 2>&1 || fail "GNU parallel: a job failed"
bash "$repo/scripts/sweep.sh" "$probe" --summary --out "$work/b" > "$work/b.log" 2>&1 || { cat "$work/b.log"; fail "--summary"; }
[ "$(wc -l < "$work/b/summary.csv")" -eq 5 ] || fail "summary of the parallel run: not 4 runs"

# --twin: the replicas run on the testbed's virtual twin, and say so.
bash "$repo/scripts/sweep.sh" "$probe" --seeds 3 --twin --out "$work/t" > "$work/t.log" 2>&1 \
  || { cat "$work/t.log"; fail "./mint sweep --twin failed"; }
grep -q 'sweep-run.sh --twin ' "$work/t/jobs.txt" || fail "jobs.txt does not carry --twin"
grep -q '"pose_source":"model"' "$work/t/s3/manifest.json" || { cat "$work/t/s3/manifest.json"; fail "--twin: the manifest's pose source is not model"; }
# (One grep: "grep | grep -q" under pipefail fails when -q's early exit
# kills the first grep with SIGPIPE.) Keys are written in sorted order.
grep -q '"source":"model",.*"type":"pose"' "$work/t/s3/mint.jsonl" || fail "--twin: no pose record says source model"
! grep -q '"source":"sift"' "$work/t/s3/mint.jsonl" || fail "--twin: a pose came from SIFT"
grep -q ',model,' "$work/t/summary.csv" || fail "--twin: summary.csv's row does not say model"
grep -q '"pose_source":"sift"' "$work/a/s3-speed_40/manifest.json" || fail "without --twin the run was not full vision"

# Replicas: the same seed, the same log; another seed, another log.
cmp -s "$work/a/s3-speed_40/mint.jsonl" "$work/b/s3-speed_40/mint.jsonl" || fail "seed 3 twice: different mint.jsonl"
! cmp -s "$work/a/s3-speed_40/mint.jsonl" "$work/a/s4-speed_40/mint.jsonl" || fail "seeds 3 and 4: the same mint.jsonl"
r3=$(grep -o '"name":"rng_draw"[^}]*' "$work/a/s3-speed_40/mint.jsonl") r4=$(grep -o '"name":"rng_draw"[^}]*' "$work/a/s4-speed_40/mint.jsonl")
[ "$r3" != "$r4" ] || fail "ns-2's RNG drew the same under seeds 3 and 4 ($r3)"
echo "sweep: ok"
