#!/usr/bin/env bash
# One short seeded libFuzzer run over a copy of the checked-in corpus (the
# run adds inputs to its corpus directory; the checked-in one stays as it is).
# Fails on a crash, a leak, a timeout or any sanitizer report.
# Usage: run-fuzz.sh HARNESS CORPUS_DIR [libFuzzer flags...]
set -euo pipefail
harness=$1 corpus=$2
shift 2
harness=$(cd "$(dirname "$harness")" 2>/dev/null && pwd)/$(basename "$harness")
[ -x "$harness" ] || { echo "fuzz: $harness is not built (test fuzz_build)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$corpus/." "$work/"
cd "$work"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
set +e
"$harness" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "$@" "$work" > "$work.log" 2>&1
rc=$?
set -e
tail -40 "$work.log"
rm -f "$work.log"
[ "$rc" -eq 0 ] || { echo "fuzz: $(basename "$harness") failed (exit $rc)" >&2; exit "$rc"; }
