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
source "$(dirname "${BASH_SOURCE[0]}")/lib/packages.sh"
require_packages setup-cross --no-install-recommends "${cross_packages[@]}"
