#!/bin/sh
# Installs qlod's build and test dependencies from Debian 12 packages. Idempotent: a second run
# installs nothing. Needs root (or sudo). Nothing is downloaded during the build itself.
set -eu
PKGS="build-essential cmake pkg-config libdraco-dev draco libtinygltf-dev nlohmann-json3-dev libstb-dev \
libtbb-dev libeigen3-dev libspdlog-dev catch2 libcli11-dev libfast-float-dev libmeshoptimizer-dev"
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $missing
