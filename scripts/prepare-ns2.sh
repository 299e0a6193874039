#!/usr/bin/env bash
# Unpacks the verified ns-2.35 orig tarball into NS_DIR, applies patches/ in
# series order and configures it against Debian's Tcl/Tk 8.6, otcl and tclcl.
# Idempotent: redone only when the tarball, the patches or this script change.
set -euo pipefail
fetch_dir=${1:?usage: prepare-ns2.sh FETCH_DIR NS_DIR}
ns_dir=${2:?usage: prepare-ns2.sh FETCH_DIR NS_DIR}
repo=$(cd "$(dirname "$0")/.." && pwd)
tarball="$fetch_dir/$(cat "$fetch_dir/orig-tarball")"

stamp_of() {
  { sha256sum "$tarball" | cut -d' ' -f1
    cat "$repo/patches/series"
    # Contents only, never paths: a clone elsewhere must find the same stamp.
    while read -r p; do [ -n "$p" ] && sha256sum < "$repo/patches/$p"; done < "$repo/patches/series"
    sha256sum < "$0"; } | sha256sum | cut -d' ' -f1
}
want=$(stamp_of)
if [ -f "$ns_dir/.mint-prepared" ] && [ "$(cat "$ns_dir/.mint-prepared")" = "$want" ]; then
  exit 0
fi

echo "mint: unpacking and patching ns-2.35 into $ns_dir" >&2
rm -rf "$ns_dir" "$ns_dir.tmp"
mkdir -p "$ns_dir.tmp"
tar -xJf "$tarball" -C "$ns_dir.tmp"
mv "$ns_dir.tmp"/ns-2.35 "$ns_dir"
rmdir "$ns_dir.tmp"
while read -r p; do
  [ -n "$p" ] || continue
  patch -d "$ns_dir" -p1 --forward --quiet < "$repo/patches/$p" \
    || { echo "mint: patch $p does not apply" >&2; exit 1; }
done < "$repo/patches/series"

# ns-2's configure looks for Tcl/Tk/otcl/tclcl in source-tree layouts that
# Debian does not have; a directory of symlinks gives it one.
multiarch=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || gcc -print-multiarch)
libdir=/usr/lib/$multiarch
layout="$ns_dir/.debian-layout"
mkdir -p "$layout"/{tcl,tk,otcl,tclcl}/lib "$layout/tclcl/bin" "$layout/tclcl/include"
ln -s /usr/include/tcl8.6/tcl-private/generic "$layout/tcl/generic"
ln -s /usr/include/tcl8.6/tcl-private/unix "$layout/tcl/unix"
ln -s "$libdir/libtcl8.6.so" "$layout/tcl/lib/"
ln -s /usr/share/tcltk/tcl8.6 "$layout/tcl/lib/tcl8.6"
ln -s /usr/include/tcl8.6/tk-private/generic "$layout/tk/generic"
ln -s /usr/include/tcl8.6/tk-private/unix "$layout/tk/unix"
ln -s "$libdir/libtk8.6.so" "$layout/tk/lib/"
ln -s /usr/share/tcltk/tk8.6 "$layout/tk/lib/tk8.6"
ln -s /usr/include/otcl.h "$layout/otcl/"
ln -s "$libdir/libotcl.so" "$layout/otcl/lib/"
for h in /usr/include/tclcl/*.h; do ln -s "$h" "$layout/tclcl/include/"; done
ln -s "$libdir/libtclcl.so" "$layout/tclcl/lib/"
ln -s /usr/bin/tcl2c++ "$layout/tclcl/bin/"

# gcc 12: Tcl 8.6 hides interp->result (USE_INTERP_RESULT), ns-2 is C++98
# code (gnu++98: xbm narrowing, std::hash/std::max clashes), and needs
# -fpermissive for void* conversions and two-phase lookup; configure's gcc
# version test is broken for gcc 12 and would leave it at -O0.
cd "$ns_dir"
CXX="g++ -std=gnu++98 -fpermissive -DUSE_INTERP_RESULT -O2" CC="gcc -O2 -DUSE_INTERP_RESULT" \
  ./configure --with-tcl="$layout/tcl" --with-tcl-ver=8.6 --with-tk="$layout/tk" --with-tk-ver=8.6 \
  --with-otcl="$layout/otcl" --with-tclcl="$layout/tclcl" > configure.log 2>&1 \
  || { tail -30 configure.log >&2; echo "mint: ns-2 configure failed (see $ns_dir/configure.log)" >&2; exit 1; }

# Debian's libtclcl was built without HAVE_INT64 (no bind(const char*, long*)):
# match it, or ns does not link.
sed -i 's|^#define HAVE_INT64.*|/* HAVE_INT64 undefined by MiNT: Debian libtclcl lacks 64-bit bind() */|' autoconf.h
echo "$want" > .mint-prepared
