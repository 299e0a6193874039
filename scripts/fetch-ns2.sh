#!/usr/bin/env bash
# Fetches Debian's ns2 source package (orig tarball only: the archive lacks
# the Debian patch tarball) into DIR and verifies it against the .dsc.
# The deb-src entries are derived from this machine's own apt sources; apt's
# state for them lives in DIR, so the system's package lists are untouched.
set -euo pipefail
dir=${1:?usage: fetch-ns2.sh DIR}
mkdir -p "$dir"
cd "$dir"

verify() {
  local dsc tarball want have
  dsc=$(ls ns2_2.35*.dsc 2>/dev/null | head -n1) || true
  [ -n "$dsc" ] || return 1
  tarball=$(awk '/^Checksums-Sha256:/{f=1;next} /^[A-Za-z]/{f=0} f && $3 ~ /orig\.tar/ {print $3}' "$dsc")
  want=$(awk -v t="$tarball" '/^Checksums-Sha256:/{f=1;next} /^[A-Za-z]/{f=0} f && $3 == t {print $1}' "$dsc")
  [ -n "$tarball" ] && [ -f "$tarball" ] || return 1
  have=$(sha256sum "$tarball" | cut -d' ' -f1)
  if [ "$have" != "$want" ]; then
    echo "mint: $dir/$tarball: sha256 $have does not match the .dsc ($want)" >&2
    rm -f "$tarball"
    return 1
  fi
  echo "$tarball" > orig-tarball
}

verify && exit 0

# deb-src twins of every enabled Debian source on this machine.
rm -rf apt && mkdir -p apt/sources.d apt/lists/partial apt/cache/archives/partial
for f in /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] || continue
  sed -E 's/^Types:.*/Types: deb-src/' "$f" > "apt/sources.d/$(basename "$f")"
done
for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
  [ -f "$f" ] || continue
  sed -nE 's/^[[:space:]]*deb[[:space:]]+/deb-src /p' "$f" > "apt/sources.d/$(basename "$f")"
done
opts=(-o Dir::Etc::SourceList=/dev/null -o "Dir::Etc::SourceParts=$PWD/apt/sources.d"
      -o "Dir::State::Lists=$PWD/apt/lists" -o "Dir::Cache=$PWD/apt/cache"
      -o APT::Sandbox::User=root)
echo "mint: fetching the ns2 source package" >&2
apt-get "${opts[@]}" update -qq >&2 || true
# apt exits 100 because Debian's patch tarball is missing: judge by the files.
apt-get "${opts[@]}" source --download-only ns2 >&2 || true
verify || { echo "mint: could not fetch and verify the ns2 orig tarball (see apt's messages above)" >&2; exit 1; }
