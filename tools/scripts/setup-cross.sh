#!/usr/bin/env bash
# Installs what the ARM cross builds need, when it is missing: Debian's cross
# g++ for aarch64 and armhf (each brings its libc/libstdc++ under
# /usr/<triplet>), qemu-user to run the target binaries on this machine,
# GoogleTest's sources (built for the target inside the cross tree), Eigen,
# cmake, and valgrind for `cross.sh callgrind`. Idempotent: with everything
# installed it only asks dpkg (well under a second).
#
#   tools/scripts/setup-cross.sh        (sourced by cross.sh, or run alone)
set -euo pipefail

cross_packages=(g++ cmake make libeigen3-dev googletest valgrind file
                g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user)
cross_missing=()
for p in "${cross_packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || cross_missing+=("$p")
done
if [ ${#cross_missing[@]} -gt 0 ]; then
    echo "setup-cross: installing ${cross_missing[*]}" >&2
    if [ "$(id -u)" -eq 0 ]; then sudo=""; else sudo="sudo"; fi
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${cross_missing[@]}" >/dev/null
fi
