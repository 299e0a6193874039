#!/usr/bin/env bash
# Runs every command of the README's tutorial (its ```sh blocks, in order)
# in a scratch copy of the checkout's layout, so the tutorial cannot rot.
# ./mint does not set itself up again (MINT_NO_SETUP): the suite runs inside
# the build it tests.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/mint-tutorial.XXXXXX)
trap 'rm -rf "$work"' EXIT
for entry in mint build examples scripts tests tcl; do ln -s "$repo/$entry" "$work/$entry"; done
# The tutorial's blocks: from "## Tutorial" to the next "## " heading.
awk '/^## Tutorial/ {on = 1; next} on && /^## / {on = 0} on && /^```sh/ {block = 1; next}
     block && /^```/ {block = 0; next} block {print}' "$repo/README.md" > "$work/tutorial.sh"
[ -s "$work/tutorial.sh" ] || { echo "FAIL: no sh blocks under ## Tutorial in README.md"; exit 1; }
echo "tutorial: $(grep -c . "$work/tutorial.sh") lines of commands"
cd "$work"
MINT_NO_SETUP=1 MINT_QUIET=1 bash -euo pipefail -x ./tutorial.sh
echo "tutorial: ok"
