#!/usr/bin/env bash
# ./mint sweep SCRIPT.tcl --seeds A-B[,C...] [--set NAME=V1,V2 ...] [-j N] [--plot NAME,...]
#                         [--twin] [--jobs-only] [--out DIR] [-- SCRIPT ARGS...]
# Independent replicas of an experiment: one run per seed (and per value of
# each --set parameter), N at a time (default 1), each in its own
# out/SCRIPT/sweep/RUN/ (mint.jsonl, trace files, ns.log, manifest.json).
# The seed goes into the testbed (its `seed:`) and ns-2's defaultRNG
# (MINT_SEED); a parameter NAME reaches the script as [mint-param NAME DEFAULT].
# Writes out/SCRIPT/sweep/summary.csv and summary.json (per run: seed,
# parameters, exit status, wall time, outcomes, final errors, collisions and
# every figure the script gave to mint-report) and plot.svg (the --plot
# figures, default every reported one, across the runs).
# --twin runs every replica on its testbed's virtual twin, as ./mint check
# does (poses from the tracker's measured error model, "source":"model"):
# much faster, labelled in every pose record and in each run's manifest.
# For other machines it writes jobs.txt (one shell line per run) for GNU
# parallel -- `parallel --sshloginfile HOSTS --joblog joblog.tsv < jobs.txt`,
# the same checkout path on every machine and out/ shared -- and slurm.sh
# (a job array over jobs.txt: `sbatch slurm.sh`); --jobs-only stops there.
# Then `./mint sweep SCRIPT --summary` tabulates whatever runs have finished.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
bin="$repo/build/bin"
say() { echo "mint sweep: $*" >&2; }
usage() { sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//'; }

[ $# -ge 1 ] || { usage; exit 2; }
case "$1" in -h|--help) usage; exit 0 ;; esac
script=$1; shift
[ -f "$script" ] || { say "no such script: $script"; exit 2; }
script=$(cd "$(dirname "$script")" && pwd)/$(basename "$script")
name=$(basename "$script" .tcl)
seeds="" jobs=1 plot="" jobs_only=0 summary_only=0 out_dir= twin=()
sets=() args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds=${2:?--seeds wants A-B}; shift 2 ;;
    --set) sets+=("${2:?--set wants NAME=V1,V2}"); shift 2 ;;
    -j) jobs=${2:?-j wants a number}; shift 2 ;;
    --plot) plot=${2:?--plot wants NAME,...}; shift 2 ;;
    --twin) twin=(--twin); shift ;;
    --jobs-only) jobs_only=1; shift ;;
    --summary) summary_only=1; shift ;;
    --out) out_dir=${2:?--out wants a directory}; shift 2 ;;
    --) shift; args=("$@"); break ;;
    *) say "unknown argument '$1' (see ./mint sweep --help)"; exit 2 ;;
  esac
done
sweep=${out_dir:-$repo/out/$name/sweep}
if [ $summary_only = 1 ]; then
  [ -d "$sweep" ] || { say "no sweep in $sweep"; exit 1; }
  exec tclsh8.6 "$repo/scripts/sweep-summary.tcl" "$(cd "$sweep" && pwd)" "$plot"
fi
[ -n "$seeds" ] || { say "--seeds A-B is required"; exit 2; }
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { say "-j wants a whole number >= 1, not '$jobs'"; exit 2; }

# Seeds: A-B ranges and single seeds, comma-separated.
seed_list=()
IFS=, read -ra parts <<< "$seeds"
for p in "${parts[@]}"; do
  if [[ "$p" =~ ^([0-9]+)-([0-9]+)$ ]]; then
    a=${BASH_REMATCH[1]} b=${BASH_REMATCH[2]}
    [ "$a" -le "$b" ] || { say "--seeds: range '$p' runs backwards"; exit 2; }
    for ((s = a; s <= b; s++)); do seed_list+=("$s"); done
  elif [[ "$p" =~ ^[0-9]+$ ]]; then
    seed_list+=("$p")
  else
    say "--seeds: '$p' is not a seed or a range A-B"; exit 2
  fi
done
for s in "${seed_list[@]}"; do
  [ "$s" -ge 1 ] && [ "$s" -le 2147483647 ] || { say "--seeds: seed $s is outside 1..2147483647"; exit 2; }
done

# Parameters: the cartesian product of every --set's values.
combos=("")
for spec in ${sets[@]+"${sets[@]}"}; do
  [[ "$spec" =~ ^([A-Za-z_][A-Za-z0-9_]*)=(.+)$ ]] || { say "--set '$spec' is not NAME=V1,V2,..."; exit 2; }
  pname=${BASH_REMATCH[1]}
  IFS=, read -ra values <<< "${BASH_REMATCH[2]}"
  next=()
  for c in "${combos[@]}"; do
    for v in "${values[@]}"; do
      [[ "$v" =~ ^[A-Za-z0-9_.+-]+$ ]] || { say "--set $pname: value '$v' must be letters, digits or _ . + -"; exit 2; }
      next+=("${c:+$c }$pname=$v")
    done
  done
  combos=("${next[@]}")
done

mkdir -p "$sweep"
sweep=$(cd "$sweep" && pwd)
# A new sweep replaces the previous one's runs (directories sSEED...).
rm -rf "$sweep"/s[0-9]* "$sweep/jobs.txt" "$sweep/joblog.tsv" "$sweep"/summary.* "$sweep/plot.svg"
quote() { printf '%q' "$1"; }
runs=0
for combo in "${combos[@]}"; do
  for s in "${seed_list[@]}"; do
    run="s$s"
    for kv in $combo; do run+="-${kv/=/_}"; done
    line="bash $(quote "$repo/scripts/sweep-run.sh")${twin[@]+ ${twin[*]}} $(quote "$sweep") $run $s $(quote "$script")"
    for kv in $combo; do line+=" $kv"; done
    line+=" --"
    for a in ${args[@]+"${args[@]}"}; do
      [ -e "$a" ] && a=$(cd "$(dirname "$a")" && pwd)/$(basename "$a")
      line+=" $(quote "$a")"
    done
    echo "$line" >> "$sweep/jobs.txt"
    runs=$((runs + 1))
  done
done
cat > "$sweep/slurm.sh" <<SLURM
#!/usr/bin/env bash
# A Slurm job array over the $runs runs of jobs.txt: sbatch $(quote "$sweep/slurm.sh")
#SBATCH --job-name=mint-sweep-$name
#SBATCH --array=1-$runs
#SBATCH --cpus-per-task=1
#SBATCH --output=$sweep/slurm-%a.log
set -euo pipefail
eval "\$(sed -n "\${SLURM_ARRAY_TASK_ID}p" $(quote "$sweep/jobs.txt"))"
SLURM
chmod +x "$sweep/slurm.sh"
say "$runs runs; job list $sweep/jobs.txt (GNU parallel), Slurm array $sweep/slurm.sh"
[ $jobs_only = 0 ] || exit 0

command -v parallel > /dev/null || { say "GNU parallel is missing (./mint setup installs it)"; exit 1; }
say "running $runs runs, $jobs at a time"
t0=$(date +%s.%N)
bar=()
[ -t 2 ] && bar=(--bar)
parallel -j "$jobs" ${bar[@]+"${bar[@]}"} --joblog "$sweep/joblog.tsv" < "$sweep/jobs.txt" || true
t1=$(date +%s.%N)
tclsh8.6 "$repo/scripts/sweep-summary.tcl" "$sweep" "$plot" "$t0" "$t1"
