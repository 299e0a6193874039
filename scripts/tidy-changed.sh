#!/usr/bin/env bash
# clang-tidy-14 (profile: .clang-tidy) on the C++ files changed against main
# (committed on this branch or not yet committed), with the build's
# compile_commands.json. Not part of ./mint test: one file takes seconds to
# tens of seconds (OpenCV and Eigen headers), the whole tree minutes.
# Usage: scripts/tidy-changed.sh [BUILD_DIR] [BASE]   (default: build, main)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
base=${2:-main}
tidy=$(command -v clang-tidy-14 || command -v clang-tidy || true)
[ -n "$tidy" ] || { echo "tidy-changed: clang-tidy-14 is not installed (Debian: apt-get install clang-tidy-14)" >&2; exit 2; }
[ -f "$build/compile_commands.json" ] ||
  { echo "tidy-changed: $build/compile_commands.json missing: configure $build (./mint setup) first" >&2; exit 2; }
mapfile -t files < <({ git diff --name-only --diff-filter=ACMR "$(git merge-base HEAD "$base")" --;
                       git ls-files --others --exclude-standard; } |
                     grep -E '\.(cc|cpp)$' | grep -vE '(^|/)(build|patches)/' | sort -u)
[ ${#files[@]} -gt 0 ] || { echo "tidy-changed: no C++ source changed against $base"; exit 0; }
echo "tidy-changed: ${#files[@]} file(s) against $base" >&2
status=0
for f in "${files[@]}"; do
  [ -f "$f" ] || continue
  # A file the build does not compile (not in compile_commands.json) has no flags to check it with.
  grep -q "\"file\": \"[^\"]*/$f\"" "$build/compile_commands.json" || { echo "tidy-changed: skip $f (not in the build)" >&2; continue; }
  "$tidy" -p "$build" --quiet "$f" || status=1
done
exit $status
