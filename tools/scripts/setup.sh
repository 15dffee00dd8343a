#!/usr/bin/env bash
# Installs the Debian 12 packages eigentrack needs (when missing) and
# configures and builds the release tree. Sourced by demo.sh and test.sh.
set -euo pipefail

EIGENTRACK_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
EIGENTRACK_BUILD="${EIGENTRACK_BUILD:-$EIGENTRACK_ROOT/build/release}"
export EIGENTRACK_ROOT EIGENTRACK_BUILD

packages=(g++ cmake make pkg-config libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox
    strace)  # strace: tests/bvh_power_cut_test.cpp records the BVH writer's system calls
source "$EIGENTRACK_ROOT/tools/scripts/lib/packages.sh"
require_packages setup "${packages[@]}"

# Packages and images for the hardware tests (virtual cameras under qemu).
if [ -f "$EIGENTRACK_ROOT/tools/scripts/setup-vm.sh" ]; then
    source "$EIGENTRACK_ROOT/tools/scripts/setup-vm.sh"
fi

cmake -S "$EIGENTRACK_ROOT" -B "$EIGENTRACK_BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$EIGENTRACK_BUILD" -j"$(nproc)"
