#!/usr/bin/env bash
# The test suite under the compiler's sanitizers (docs/static-analysis.md).
#
#   tools/scripts/sanitize.sh asan   build build/asan (preset asan: AddressSanitizer,
#                                    UndefinedBehaviorSanitizer, LeakSanitizer) and run
#                                    the whole ctest suite in it, but the VM tests
#   tools/scripts/sanitize.sh tsan   build the tests of the threaded capture path in
#                                    build/tsan (preset tsan: ThreadSanitizer) and run them
#
# The VM tests (label vm, tests/vm) are left out of the asan run: they boot
# Debian's kernel under qemu and the probes run inside the guest, where no
# sanitizer runtime is. A sanitizer finding fails its test (the presets set
# ASAN_OPTIONS, UBSAN_OPTIONS and TSAN_OPTIONS so that it aborts).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
what="${1:-}"
case "$what" in
    asan | tsan) ;;
    *) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
esac

# GCC's sanitizer runtimes (libasan, libubsan, libtsan) come with g++.
packages=(g++ cmake make pkg-config libeigen3-dev libgtest-dev libgmock-dev)
source "$root/tools/scripts/lib/packages.sh"
require_packages sanitize "${packages[@]}"

cd "$root"
cmake --preset "$what" >/dev/null
case "$what" in
    asan)
        cmake --build --preset asan
        ;;
    tsan)
        # The threads of the capture path: libcamera's completion thread and
        # the daemon's loop through SpscQueue and the eventfd
        # (hal_spsc_queue_threads_test, hal_luma_conversion_test), and the
        # Y4M reader fed through a pipe by another thread (y4m_test). The
        # rest of the firmware runs on one thread.
        cmake --build --preset tsan --target hal_spsc_queue_threads_test hal_luma_conversion_test y4m_test
        ;;
esac
ctest --preset "$what"
