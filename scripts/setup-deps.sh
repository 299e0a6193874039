#!/usr/bin/env bash
# Installs the Debian packages MiNT needs, by name. Idempotent: does nothing
# when every package is already installed.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config dpkg-dev xz-utils patch ca-certificates
  tcl8.6-dev tk8.6-dev libotcl1-dev libtclcl1-dev tclcl
  libx11-dev libxt-dev libxmu-dev
  libopencv-dev libopencv-contrib-dev libeigen3-dev libjpeg-dev
  libserialport-dev libcppunit-dev
  libzmq3-dev cppzmq-dev libprotobuf-dev protobuf-compiler
  libyaml-cpp-dev libapriltag-dev nlohmann-json3-dev
  libcpp-httplib-dev chromium
  parallel
  clang-14 libfuzzer-14-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

SUDO=
[ "$(id -u)" -eq 0 ] || SUDO=sudo
echo "mint: installing Debian packages: ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
