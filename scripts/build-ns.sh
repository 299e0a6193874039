#!/usr/bin/env bash
# Runs ns-2's own make with the MiNT hook (ns2-mint/ns2-mint.mk), keeping
# ns's voluminous compiler output in a log and showing its tail on failure.
set -euo pipefail
ns_dir=$1 repo=$2 obj_dir=$3 log=$4 out=$5
shift 5
jobs=$(nproc 2>/dev/null || echo 2)
if ! make -C "$ns_dir" -j"$jobs" \
    MINT_MK="$repo/ns2-mint/ns2-mint.mk" MINT_ROOT="$repo" MINT_OBJ_DIR="$obj_dir" MINT_LIBS="$*" \
    ns > "$log" 2>&1; then
  grep -E 'error|Error' "$log" | head -20 >&2 || true
  tail -20 "$log" >&2
  echo "mint: building ns failed (full log: $log)" >&2
  exit 1
fi
mkdir -p "$(dirname "$out")"
ln -sf "$ns_dir/ns" "$out"
