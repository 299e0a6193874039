#!/usr/bin/env bash
# Configures (once) and builds the fuzz build: clang-14 with libFuzzer and
# ASan/UBSan, only the harnesses and the libraries they link (ccache when
# installed). Usage: build-fuzz.sh SOURCE_DIR FUZZ_BUILD_DIR
set -euo pipefail
src=$1 dir=$2
for tool in clang-14 clang++-14; do
  command -v "$tool" > /dev/null || { echo "fuzz: $tool is not installed (scripts/setup-deps.sh installs it)" >&2; exit 1; }
done
mkdir -p "$dir"
if [ ! -f "$dir/CMakeCache.txt" ]; then
  args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER="$(command -v clang-14)"
        -DCMAKE_CXX_COMPILER="$(command -v clang++-14)" -DMINT_FUZZ=ON "-DMINT_SKIP_MODULES=view;ns2-mint")
  if command -v ccache > /dev/null; then
    args+=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
  cmake -S "$src" -B "$dir" "${args[@]}" > "$dir/cmake-configure.log" 2>&1 \
    || { cat "$dir/cmake-configure.log" >&2; rm -f "$dir/CMakeCache.txt"; echo "fuzz: cmake configure failed" >&2; exit 1; }
fi
cmake --build "$dir" -j2 --target mint_fuzz_harnesses > "$dir/cmake-build.log" 2>&1 \
  || { grep -E 'error' "$dir/cmake-build.log" | head -30 >&2; tail -20 "$dir/cmake-build.log" >&2
       echo "fuzz: build failed (log: $dir/cmake-build.log)" >&2; exit 1; }
